//! What a file uses that trisample ignores or approximates ([`super::Loaded::ignored`]): one
//! line per kind, naming the first few elements concerned.

/// What the file uses that is ignored, grouped by kind, in the order first met.
#[derive(Default)]
pub(super) struct Ignored {
    entries: Vec<(String, Vec<String>)>,
}

impl Ignored {
    pub(super) fn note(&mut self, what: &str, element: Option<String>) {
        let at = match self.entries.iter().position(|(w, _)| w == what) {
            Some(at) => at,
            None => {
                self.entries.push((what.to_string(), Vec::new()));
                self.entries.len() - 1
            }
        };
        let elements = &mut self.entries[at].1;
        if let Some(e) = element {
            if !elements.contains(&e) {
                elements.push(e);
            }
        }
    }

    /// The kinds of things noted as skipped (what an empty scene's error explains itself with).
    pub(super) fn skipped(&self) -> Vec<&str> {
        self.entries.iter().filter(|(w, _)| w.contains("skipped")).map(|(w, _)| w.as_str()).collect()
    }

    pub(super) fn into_list(self) -> Vec<String> {
        const SHOWN: usize = 4;
        self.entries
            .into_iter()
            .map(|(what, elements)| {
                if elements.is_empty() {
                    return what;
                }
                let mut list = elements[..elements.len().min(SHOWN)].join(", ");
                if elements.len() > SHOWN {
                    list += &format!(" and {} more", elements.len() - SHOWN);
                }
                format!("{what}: {list}")
            })
            .collect()
    }
}
