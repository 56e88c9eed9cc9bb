//! What the real MCAP readers (Rust, TypeScript) accept of a recording.


use mcap::read::{MessageStream, Summary};

/// What the strictest readers (Foxglove's `McapIndexedReader` among them) demand of a
/// finished file: every chunk holds messages and indexes them, no message or attachment at
/// time 0, and the statistics agree with the messages and chunks.
pub fn assert_every_reader_accepts(bytes: &[u8]) {
    let index = Summary::read(bytes).expect("summary reads").expect("a finished file has a summary");
    let stats = index.stats.as_ref().expect("statistics");
    assert!(!index.chunk_indexes.is_empty(), "no chunk");
    assert_eq!(stats.chunk_count as usize, index.chunk_indexes.len());
    for (i, chunk) in index.chunk_indexes.iter().enumerate() {
        assert!(!chunk.message_index_offsets.is_empty() && chunk.message_index_length > 0, "chunk {i} indexes no message: {chunk:?}");
        assert!(chunk.message_start_time > 0 && chunk.message_start_time <= chunk.message_end_time, "chunk {i} times: {chunk:?}");
        assert!(chunk.message_start_time >= stats.message_start_time && chunk.message_end_time <= stats.message_end_time);
    }
    for attachment in &index.attachment_indexes {
        assert!(attachment.log_time > 0 && attachment.create_time > 0, "attachment at time 0: {attachment:?}");
    }
    let mut per_channel = std::collections::BTreeMap::<u16, u64>::new();
    let (mut first, mut last, mut count) = (u64::MAX, 0, 0u64);
    for message in MessageStream::new(bytes).expect("starts with magic") {
        let message = message.expect("every message reads");
        assert!(message.log_time > 0, "message at time 0 on {}", message.channel.topic);
        *per_channel.entry(message.channel.id).or_default() += 1;
        (first, last, count) = (first.min(message.log_time), last.max(message.log_time), count + 1);
    }
    assert_eq!((stats.message_count, stats.message_start_time, stats.message_end_time), (count, first, last));
    assert_eq!(stats.channel_message_counts, per_channel);
}


/// Installs the npm packages of the viewer checks once per test process
/// (`tests/viewers/foxglove/setup.sh`: `npm ci` into `target/viewers/foxglove-deps`, a no-op
/// when done). Fails the test, saying what to install, where Node.js is missing.
pub fn viewer_npm_packages() {
    static ONCE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    let result = ONCE.get_or_init(|| {
        let output = std::process::Command::new("bash")
            .arg("tests/viewers/foxglove/setup.sh")
            .output()
            .map_err(|e| format!("cannot run tests/viewers/foxglove/setup.sh: {e}"))?;
        if output.status.success() {
            Ok(())
        } else {
            Err(format!(
                "tests/viewers/foxglove/setup.sh failed (Node.js and npm are needed: `bash .ci/run` installs them): {}",
                String::from_utf8_lossy(&output.stderr)
            ))
        }
    });
    if let Err(message) = result {
        panic!("{message}");
    }
}

/// Reads each file with `@mcap/core`'s `McapIndexedReader`, the TypeScript reference reader
/// Foxglove uses (`tests/viewers/foxglove/mcap-check.mjs`): chunk indexes, message times,
/// statistics against the messages read. True when every file passes, with what it printed.
pub fn typescript_reader_accepts(files: &[&std::path::Path]) -> (bool, String) {
    viewer_npm_packages();
    let output = std::process::Command::new("node")
        .arg("tests/viewers/foxglove/mcap-check.mjs")
        .args(files)
        .output()
        .expect("node runs (Node.js is needed: `bash .ci/run` installs it)");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let passed = stdout.lines().filter(|line| line.contains("\"ok\":true")).count();
    (output.status.success() && passed == files.len(), stdout + &String::from_utf8_lossy(&output.stderr))
}

/// [`typescript_reader_accepts`], failing the test with the reader's verdict otherwise.
pub fn assert_typescript_reader_accepts(files: &[&std::path::Path]) {
    let (accepted, printed) = typescript_reader_accepts(files);
    assert!(accepted, "@mcap/core refuses a recording:\n{printed}");
}
