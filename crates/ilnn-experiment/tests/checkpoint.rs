//! A checkpoint truncated at any byte, or with any one byte changed, is refused: it is never resumed as a
//! different run, and never panics.

use std::path::Path;

use ilnn_experiment::Experiment;
use ilnn_experiment::plumbing::{checkpoint_bytes, parse_checkpoint};

fn checkpoint_of_a_short_run() -> Vec<u8> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // The analytic arm: the checkpoint's format is the same for every backend, and this file runs without MuJoCo.
    let text = "trials = 2\n[plant]\nbackend = \"analytic\"\n[reference]\nkind = \"rest_to_rest\"\n\
                duration = 0.03\nstart = [0.0, 0.0]\ngoal = [0.1, -0.1]\n";
    let outcome = Experiment::from_toml(text, &root).unwrap().run().unwrap();
    let dir = tempfile::tempdir().unwrap();
    outcome.write(&dir.path().join("run"), false).unwrap();
    std::fs::read(dir.path().join("run/checkpoint.json")).unwrap()
}

#[test]
fn every_truncation_and_every_changed_byte_is_refused() {
    let bytes = checkpoint_of_a_short_run();
    let shown = Path::new("run/checkpoint.json");
    let cp = parse_checkpoint(&bytes, shown).unwrap();
    // Written back, the same bytes.
    assert_eq!(checkpoint_bytes(&cp).unwrap(), bytes);
    assert!(bytes.len() > 1000, "a real checkpoint: {} bytes", bytes.len());
    for len in 0..bytes.len() {
        let e = parse_checkpoint(&bytes[..len], shown).unwrap_err();
        assert!(e.is_input() && e.to_string().contains("is damaged"), "truncated at {len}: {e}");
    }
    for at in 0..bytes.len() {
        for flip in [0x01u8, 0x20] {
            let mut b = bytes.clone();
            b[at] ^= flip;
            let e = parse_checkpoint(&b, shown).unwrap_err();
            assert!(e.to_string().contains("is damaged"), "byte {at}: {e}");
        }
    }
}

#[test]
fn the_checksum_is_the_sha256_of_the_content_without_it() {
    use sha2::{Digest, Sha256};
    let bytes = checkpoint_of_a_short_run();
    let text = String::from_utf8(bytes).unwrap();
    let at = text.rfind(",\"checksum\":\"").expect("the checksum is the last key");
    let sum = &text[at + 13..text.len() - 2];
    let content = format!("{}}}", &text[..at]);
    let hex: String = Sha256::digest(content.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(sum, hex);
    // The content alone is the checkpoint.
    let v: serde_json::Value = serde_json::from_str(&content).unwrap();
    assert!(v["progress"]["next_trial"].as_u64() == Some(2) && v.get("checksum").is_none());
}
