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
    }
}
