//! Rerun's RRD stream framing (the `.rrd`/`.rbl` file format of Rerun 0.41) and the protobuf
//! messages it carries, as in `re_log_encoding` and `rerun/v1alpha1/{log_msg,common}.proto`:
//!
//! ```text
//! StreamHeader  "RRF2" | version [0, 41, 0, 0] | options [compression, serializer = 2 protobuf, 0, 0]
//! Message*      kind u64 LE (0 End, 1 SetStoreInfo, 2 ArrowMsg, 3 BlueprintActivationCommand)
//!               | length u64 LE | protobuf body
//! StreamFooter  RrdFooter offset u64 | length u64 | xxh32 of the RrdFooter (seed 7850921)
//!               | "RRF2" | "FOOT" | 1u32
//! ```
//! Arrow payloads (chunks, the manifest's dataframe) are LZ4 blocks (`lz4_flex::block`, the
//! uncompressed size beside them). The `End` message's body is the `RrdFooter`: one `RrdManifest` per store, indexing its chunks
//! (`rerun rrd verify` requires it).

pub const FOURCC: &[u8; 4] = b"RRF2";
/// The Rerun version the stream claims (0.41.0): viewers migrate older data, so claim what the
/// chunks were modelled on.
pub const VERSION: [u8; 4] = [0, 41, 0, 0];
/// Stream options: LZ4 (each ArrowMsg payload says its own compression), protobuf serializer.
pub const OPTIONS: [u8; 4] = [1, 2, 0, 0];
pub const FOOTER_ID: &[u8; 4] = b"FOOT";
pub const FOOTER_CRC_SEED: u32 = 7_850_921;
pub const STREAM_FOOTER_BYTES: usize = 32;

pub const KIND_END: u64 = 0;
pub const KIND_SET_STORE_INFO: u64 = 1;
pub const KIND_ARROW_MSG: u64 = 2;
pub const KIND_BLUEPRINT_ACTIVATION: u64 = 3;

pub const STORE_KIND_BLUEPRINT: i32 = 2;
pub const COMPRESSION_NONE: i32 = 1;
pub const COMPRESSION_LZ4: i32 = 2;
pub const ENCODING_ARROW_IPC: i32 = 1;
pub const ENCODER_VERSION_V0: i32 = 1;
pub const STORE_SOURCE_OTHER: i32 = 6;

/// A time-based unique id (`re_tuid`): nanoseconds and a counter.
#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
pub struct Tuid {
    #[prost(fixed64, optional, tag = "1")]
    pub time_ns: Option<u64>,
    #[prost(fixed64, optional, tag = "2")]
    pub inc: Option<u64>,
}

impl Tuid {
    pub fn new(time_ns: u64, inc: u64) -> Self {
        Tuid { time_ns: Some(time_ns), inc: Some(inc) }
    }

    /// Big-endian bytes, as in Arrow `RowId`/`ChunkId` columns (sorts like the id).
    pub fn bytes(&self) -> [u8; 16] {
        let mut out = [0; 16];
        out[..8].copy_from_slice(&self.time_ns.unwrap_or(0).to_be_bytes());
        out[8..].copy_from_slice(&self.inc.unwrap_or(0).to_be_bytes());
        out
    }

    /// `chunk_…` as Rerun prints chunk ids (time upper-case hex, counter lower-case hex).
    pub fn chunk_name(&self) -> String {
        format!("chunk_{:016X}{:016x}", self.time_ns.unwrap_or(0), self.inc.unwrap_or(0))
    }
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ApplicationId {
    #[prost(string, tag = "1")]
    pub id: String,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct StoreId {
    #[prost(int32, tag = "1")]
    pub kind: i32,
    #[prost(string, tag = "2")]
    pub recording_id: String,
    #[prost(message, optional, tag = "3")]
    pub application_id: Option<ApplicationId>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct SetStoreInfo {
    #[prost(message, optional, tag = "1")]
    pub row_id: Option<Tuid>,
    #[prost(message, optional, tag = "2")]
    pub info: Option<StoreInfo>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct StoreInfo {
    #[prost(message, optional, tag = "2")]
    pub store_id: Option<StoreId>,
    #[prost(message, optional, tag = "5")]
    pub store_source: Option<StoreSource>,
    #[prost(message, optional, tag = "6")]
    pub store_version: Option<StoreVersion>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct StoreSource {
    #[prost(int32, tag = "1")]
    pub kind: i32,
    #[prost(message, optional, tag = "2")]
    pub extra: Option<StoreSourceExtra>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct StoreSourceExtra {
    #[prost(bytes = "vec", tag = "1")]
    pub payload: Vec<u8>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct StoreVersion {
    /// `i32::from_le_bytes([major, minor, patch, meta])`.
    #[prost(int32, tag = "1")]
    pub crate_version_bits: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ArrowMsg {
    #[prost(message, optional, tag = "1")]
    pub store_id: Option<StoreId>,
    #[prost(message, optional, tag = "6")]
    pub chunk_id: Option<Tuid>,
    #[prost(int32, tag = "2")]
    pub compression: i32,
    #[prost(uint64, tag = "3")]
    pub uncompressed_size: u64,
    #[prost(int32, tag = "4")]
    pub encoding: i32,
    #[prost(bytes = "vec", tag = "5")]
    pub payload: Vec<u8>,
    #[prost(bool, optional, tag = "7")]
    pub is_static: Option<bool>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct BlueprintActivationCommand {
    #[prost(message, optional, tag = "1")]
    pub blueprint_id: Option<StoreId>,
    #[prost(bool, tag = "2")]
    pub make_active: bool,
    #[prost(bool, tag = "3")]
    pub make_default: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RrdFooter {
    #[prost(message, repeated, tag = "1")]
    pub manifests: Vec<RrdManifest>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RrdManifest {
    #[prost(message, optional, tag = "1")]
    pub store_id: Option<StoreId>,
    #[prost(message, optional, tag = "2")]
    pub sorbet_schema: Option<Schema>,
    #[prost(bytes = "vec", optional, tag = "3")]
    pub sorbet_schema_sha256: Option<Vec<u8>>,
    #[prost(message, optional, tag = "4")]
    pub data: Option<DataframePart>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct Schema {
    #[prost(bytes = "vec", optional, tag = "1")]
    pub arrow_schema: Option<Vec<u8>>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct DataframePart {
    #[prost(int32, tag = "1")]
    pub encoder_version: i32,
    #[prost(bytes = "vec", optional, tag = "2")]
    pub payload: Option<Vec<u8>>,
    #[prost(int32, tag = "3")]
    pub compression: i32,
    #[prost(uint64, tag = "4")]
    pub uncompressed_size: u64,
}

/// Writes the stream: header, messages, then (from the caller) the footer.
pub struct StreamWriter {
    pub bytes: Vec<u8>,
}

impl StreamWriter {
    pub fn new() -> Self {
        let mut bytes = Vec::with_capacity(1 << 16);
        bytes.extend_from_slice(FOURCC);
        bytes.extend_from_slice(&VERSION);
        bytes.extend_from_slice(&OPTIONS);
        StreamWriter { bytes }
    }

    /// Appends one message; returns the byte span of its body (offset from the stream start,
    /// length), which is what an RRD manifest indexes.
    pub fn message(&mut self, kind: u64, body: &impl prost::Message) -> (u64, u64) {
        let encoded = body.encode_to_vec();
        self.bytes.extend_from_slice(&kind.to_le_bytes());
        self.bytes.extend_from_slice(&(encoded.len() as u64).to_le_bytes());
        let start = self.bytes.len() as u64;
        self.bytes.extend_from_slice(&encoded);
        (start, encoded.len() as u64)
    }

    /// The `End` message with the footer, then the stream footer pointing at it.
    pub fn finish(mut self, footer: &RrdFooter) -> Vec<u8> {
        let (start, len) = self.message(KIND_END, footer);
        let crc = xxh32(&self.bytes[start as usize..(start + len) as usize], FOOTER_CRC_SEED);
        self.bytes.extend_from_slice(&start.to_le_bytes());
        self.bytes.extend_from_slice(&len.to_le_bytes());
        self.bytes.extend_from_slice(&crc.to_le_bytes());
        self.bytes.extend_from_slice(FOURCC);
        self.bytes.extend_from_slice(FOOTER_ID);
        self.bytes.extend_from_slice(&1u32.to_le_bytes());
        self.bytes
    }
}

/// One framed message read back: its kind, where its body starts, and the body.
#[derive(Clone, Debug, PartialEq)]
pub struct RawMessage {
    pub kind: u64,
    pub offset: u64,
    pub body: Vec<u8>,
}

/// Reads a stream written by [`StreamWriter`] back into its messages (for tests and checks):
/// checks the header, the framing, and the stream footer's span and checksum.
pub fn read_stream(bytes: &[u8]) -> Result<Vec<RawMessage>, String> {
    if bytes.len() < 12 + STREAM_FOOTER_BYTES || &bytes[..4] != FOURCC {
        return Err("not an RRD stream (no RRF2 header)".into());
    }
    if bytes[8..12] != OPTIONS {
        return Err(format!("unexpected stream options {:?}", &bytes[8..12]));
    }
    let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
    let footer_at = bytes.len() - STREAM_FOOTER_BYTES;
    let mut messages = Vec::new();
    let mut at = 12;
    while at < footer_at {
        if at + 16 > footer_at {
            return Err(format!("truncated message header at {at}"));
        }
        let (kind, len) = (u64_at(at), u64_at(at + 8) as usize);
        let offset = at + 16;
        if offset + len > footer_at || kind > KIND_BLUEPRINT_ACTIVATION {
            return Err(format!("bad message (kind {kind}, {len} bytes) at {at}"));
        }
        messages.push(RawMessage { kind, offset: offset as u64, body: bytes[offset..offset + len].to_vec() });
        at = offset + len;
    }
    let footer = &bytes[footer_at..];
    let (start, len) = (u64_at(footer_at) as usize, u64_at(footer_at + 8) as usize);
    let crc = u32::from_le_bytes(footer[16..20].try_into().expect("4 bytes"));
    if &footer[20..24] != FOURCC || &footer[24..28] != FOOTER_ID || footer[28..32] != 1u32.to_le_bytes() {
        return Err("bad stream footer".into());
    }
    let end = messages.last().filter(|m| m.kind == KIND_END).ok_or("no End message before the stream footer")?;
    if start as u64 != end.offset || len != end.body.len() {
        return Err("the stream footer does not point at the End message".into());
    }
    if xxh32(&end.body, FOOTER_CRC_SEED) != crc {
        return Err("stream footer checksum mismatch".into());
    }
    Ok(messages)
}

// --- LZ4 blocks and hashes (crates) ---------------------------------------------------------

/// Compresses `input` as one LZ4 block (no frame, no size prefix: the message carries the
/// uncompressed size, as `re_log_encoding` writes it).
pub fn lz4_compress(input: &[u8]) -> Vec<u8> {
    lz4_flex::block::compress(input)
}

/// Decompresses one LZ4 block of known size (for readers of these files).
pub fn lz4_decompress(input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let out = lz4_flex::block::decompress(input, size).map_err(|e| format!("LZ4 block: {e}"))?;
    if out.len() != size {
        return Err(format!("LZ4 block is {} bytes, expected {size}", out.len()));
    }
    Ok(out)
}

/// XXH32 (the RRD stream footer's checksum).
pub fn xxh32(data: &[u8], seed: u32) -> u32 {
    xxhash_rust::xxh32::xxh32(data, seed)
}

/// XXH64 (Rerun hashes application ids it has to normalise with it, seed 0).
pub fn xxh64(data: &[u8], seed: u64) -> u64 {
    xxhash_rust::xxh64::xxh64(data, seed)
}

/// SHA-256 (the RRD manifest carries one of its sorbet schema).
pub fn sha256(data: &[u8]) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(data).into()
}

/// Decodes a protobuf body (for readers of [`read_stream`]'s output).
pub fn decode<M: prost::Message + Default>(body: &[u8]) -> Result<M, String> {
    M::decode(body).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_match_their_reference_vectors() {
        assert_eq!(xxh32(b"", 0), 0x02CC_5D05);
        assert_eq!(xxh32(b"abc", 0), 0x32D1_53FF);
        assert_eq!(xxh32(b"Nobody inspects the spammish repetition", 0), 0xE229_3B2F);
        assert_eq!(xxh64(b"", 0), 0xEF46_DB37_51D8_E999);
        assert_eq!(xxh64(b"abc", 0), 0x44BC_2CF5_AD77_0999);
        assert_eq!(xxh64(b"Nobody inspects the spammish repetition", 0), 0xFBCE_A83C_8A37_8BF1);
        let hex = |b: [u8; 32]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
        assert_eq!(hex(sha256(b"abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(
            hex(sha256(&[b'a'; 1000])),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3"
        );
    }

    #[test]
    fn lz4_round_trips() {
        let text: Vec<u8> = (0..5000u32).flat_map(|i| format!("rerun:component {} ", i % 37).into_bytes()).collect();
        for input in [&b""[..], b"abc", b"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", &text] {
            let packed = lz4_compress(input);
            assert_eq!(lz4_decompress(&packed, input.len()).unwrap(), input);
        }
        assert!(lz4_compress(&text).len() < text.len() / 4);
    }

    #[test]
    fn tuid_names_and_bytes_sort_like_rerun() {
        let id = Tuid::new(0x18F1_72CA_CD0A_2F2A, 0x3d1d_c6dd_3e2f_52c7);
        assert_eq!(id.chunk_name(), "chunk_18F172CACD0A2F2A3d1dc6dd3e2f52c7");
        assert_eq!(id.bytes()[0], 0x18);
        assert_eq!(id.bytes()[15], 0xc7);
    }
}
