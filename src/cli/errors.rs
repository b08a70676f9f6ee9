//! The library's errors as the command line reports them: an error about a setting
//! (`setting::SettingError`, in the library's words) names the flag that sets it.

use crate::setting::{LimitError, Setting, SettingError};

/// The flag that sets `setting`.
pub fn flag(setting: Setting) -> &'static str {
    match setting {
        Setting::Bounces => "--bounces",
        Setting::LightSamples => "--light-samples",
        Setting::Exposure => "--exposure",
        Setting::Levels => "--levels",
        Setting::Backend => "--backend",
        Setting::Device => "--device",
        Setting::Validation => "--validate",
        Setting::CameraPath => "--path",
        Setting::PathFrames => "--path-frames",
        Setting::ImageSize => "--width/--height",
        Setting::Supersampling => "--ss",
        Setting::StripSamples => "--strip-samples",
        Setting::View => "--view",
    }
}

/// `{e:#}` (each cause after the one it explains, joined by ": "), with every setting's error
/// naming its flag, and every limit's the flags that lower it.
pub fn describe_error(e: &anyhow::Error) -> String {
    let as_flag = |s: &SettingError| s.describe(flag(s.setting));
    let mut parts: Vec<String> = e
        .chain()
        .map(|cause| match (cause.downcast_ref::<SettingError>(), cause.downcast_ref::<LimitError>()) {
            (Some(s), _) => as_flag(s),
            (_, Some(l)) => l.describe(flag),
            _ => cause.to_string(),
        })
        .collect();
    // A setting's error given as context is the outermost cause, which the chain shows only as
    // its message.
    if let Some(s) = e.downcast_ref::<SettingError>() {
        if parts[0] == s.to_string() {
            parts[0] = as_flag(s);
        }
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    fn bounces() -> SettingError {
        SettingError::new(Setting::Bounces, 65, "at most 64")
    }

    #[test]
    fn a_setting_error_names_its_flag_wherever_it_is_in_the_chain() {
        let root: anyhow::Error = bounces().into();
        assert_eq!(describe_error(&root), "--bounces 65: at most 64");
        let wrapped = Err::<(), _>(root).context("frame 3").unwrap_err();
        assert_eq!(describe_error(&wrapped), "frame 3: --bounces 65: at most 64");
        let as_context = Err::<(), _>(anyhow::anyhow!("no such file")).context(bounces()).unwrap_err();
        assert_eq!(describe_error(&as_context), "--bounces 65: at most 64: no such file");
        let limit: anyhow::Error = LimitError::new("too big", &[Setting::ImageSize, Setting::Supersampling]).into();
        assert_eq!(describe_error(&limit), "too big; lower --width/--height or --ss");
        let plain = anyhow::anyhow!("outer").context("more");
        assert_eq!(describe_error(&plain), format!("{plain:#}"));
    }
}
