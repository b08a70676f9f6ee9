//! The validation layer's best-practices checks (NVIDIA and AMD vendor checks included) say
//! nothing that docs/BEST-PRACTICES.md does not answer: a frame of each kind of plan, rendered
//! with best practices on, may print only the message IDs that file names, and no standard
//! validation message at all.

use std::collections::BTreeSet;
use std::process::Command;

const ENABLES: &str = "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT:\
VALIDATION_CHECK_ENABLE_VENDOR_SPECIFIC_NVIDIA:VALIDATION_CHECK_ENABLE_VENDOR_SPECIFIC_AMD";
const PREFIX: &str = "UNASSIGNED-BestPractices-";

/// The IDs the "Answered" table of docs/BEST-PRACTICES.md names in its first column.
fn answered() -> BTreeSet<String> {
    let doc = include_str!("../docs/BEST-PRACTICES.md");
    let table = doc.split("## Answered").nth(1).expect("an Answered section");
    table
        .lines()
        .filter(|l| l.starts_with("| `"))
        .flat_map(|l| {
            l.split('|').nth(1).unwrap_or("").split('`').skip(1).step_by(2).map(str::to_string).collect::<Vec<_>>()
        })
        .collect()
}

/// The IDs of every message a render with best practices printed (the logger's lines).
fn message_ids(log: &str) -> Vec<String> {
    log.lines().filter_map(|l| l.split("[ ").nth(1).and_then(|r| r.split(" ]").next())).map(str::to_string).collect()
}

#[test]
fn every_best_practices_message_is_answered() {
    let answered = answered();
    assert!(answered.contains("Pipeline-SortAndBind"), "{answered:?}");
    let out = std::env::temp_dir().join(format!("trisample-bp-{}.png", std::process::id()));
    let plans: [&[&str]; 3] = [
        &["--method", "tri", "--levels", "3", "--threshold", "0.05"],
        &["--method", "selective"],
        &["--method", "ssaa", "--ss", "2", "--backend", "rayquery"],
    ];
    for plan in plans {
        let mut args = vec!["render", "--width", "32", "--height", "32", "--validate", "--out", out.to_str().unwrap()];
        args.extend_from_slice(plan);
        let o = Command::new(env!("CARGO_BIN_EXE_trisample"))
            .env("VK_LAYER_ENABLES", ENABLES)
            .args(&args)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&o.stderr);
        assert!(!log.contains("panicked"), "{plan:?}: {log}");
        let ids = message_ids(&log);
        // The command fails while answered messages remain; it must have rendered first.
        assert!(out.exists(), "{plan:?}: no image: {log}");
        for id in &ids {
            let short = id.strip_prefix(PREFIX);
            assert!(
                short.is_some_and(|s| answered.contains(s)),
                "{plan:?}: '{id}' is not answered in docs/BEST-PRACTICES.md"
            );
        }
        std::fs::remove_file(&out).ok();
    }
}
