//! Helpers shared by the integration tests (each test file that needs them declares
//! `mod common;`).
#![allow(dead_code)]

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

