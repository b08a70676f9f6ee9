//! Errors about the value of one setting, in the library's words ("bounces 65: at most 64"). The
//! library does not know how a value was given; the CLI, which does, names the flag instead
//! (`cli::describe_error`: "--bounces 65: at most 64"), so both read the same and neither names
//! the other's terms.

/// A setting a frame, a renderer or a camera path is made with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    Bounces,
    LightSamples,
    Exposure,
    Levels,
    Backend,
    Device,
    Validation,
    CameraPath,
    PathFrames,
    ImageSize,
    Supersampling,
    StripSamples,
    View,
}

impl Setting {
    /// The setting's name in the library's messages.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Bounces => "bounces",
            Setting::LightSamples => "light samples",
            Setting::Exposure => "exposure",
            Setting::Levels => "levels",
            Setting::Backend => "back-end",
            Setting::Device => "device",
            Setting::Validation => "validation",
            Setting::CameraPath => "camera path",
            Setting::PathFrames => "path frames",
            Setting::ImageSize => "the image size",
            Setting::Supersampling => "the supersampling factor S",
            Setting::StripSamples => "the strip's samples",
            Setting::View => "view",
        }
    }
}

/// A setting's value that cannot be used, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe(self.setting.name()))]
pub struct SettingError {
    pub setting: Setting,
    /// The value as given (empty for a switch).
    pub value: String,
    pub problem: String,
}

impl SettingError {
    pub fn new(setting: Setting, value: impl ToString, problem: impl Into<String>) -> SettingError {
        SettingError { setting, value: value.to_string(), problem: problem.into() }
    }

    /// The message with the setting called `name` ("NAME VALUE: PROBLEM").
    pub fn describe(&self, name: &str) -> String {
        match self.value.is_empty() {
            true => format!("{name}: {}", self.problem),
            false => format!("{name} {}: {}", self.value, self.problem),
        }
    }
}

/// A frame the device cannot hold: what exceeds which limit, and the settings that, lowered,
/// would bring it within.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe(Setting::name))]
pub struct LimitError {
    pub problem: String,
    pub lower: Vec<Setting>,
}

impl LimitError {
    pub fn new(problem: impl Into<String>, lower: &[Setting]) -> LimitError {
        LimitError { problem: problem.into(), lower: lower.to_vec() }
    }

    /// The message with each setting called by `name` ("PROBLEM; lower A, B or C").
    pub fn describe(&self, name: impl Fn(Setting) -> &'static str) -> String {
        let names: Vec<&str> = self.lower.iter().map(|&s| name(s)).collect();
        let list = match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => return self.problem.clone(),
        };
        format!("{}; lower {list}", self.problem)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_setting_error_names_the_setting_its_value_and_the_problem() {
        let e = SettingError::new(Setting::LightSamples, 2000, "at most 1024");
        assert_eq!(e.to_string(), "light samples 2000: at most 1024");
        assert_eq!(e.describe("--light-samples"), "--light-samples 2000: at most 1024");
        let switch = SettingError::new(Setting::Validation, "", "the layer is not installed");
        assert_eq!(switch.to_string(), "validation: the layer is not installed");
        let limit = LimitError::new("too big", &[Setting::StripSamples, Setting::Supersampling, Setting::ImageSize]);
        assert_eq!(
            limit.to_string(),
            "too big; lower the strip's samples, the supersampling factor S or the image size"
        );
    }
}
