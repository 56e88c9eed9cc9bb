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

// --- LZ4 block format -----------------------------------------------------------------------

/// Compresses `input` as one LZ4 block (<https://github.com/lz4/lz4/blob/dev/doc/lz4_Block_format.md>):
/// greedy matching on a hash of 4-byte sequences. The last 5 bytes are literals and no match
/// starts in the last 12, as the format requires.
pub fn lz4_compress(input: &[u8]) -> Vec<u8> {
    const MIN_MATCH: usize = 4;
    const MATCH_START_LIMIT: usize = 12;
    const LAST_LITERALS: usize = 5;
    let n = input.len();
    let mut out = Vec::with_capacity(n / 2 + 16);
    let mut table = vec![0u32; 1 << 14];
    let (mut anchor, mut i) = (0, 0);
    let word = |at: usize| u32::from_le_bytes(input[at..at + 4].try_into().expect("4 bytes"));
    while n > MATCH_START_LIMIT && i < n - MATCH_START_LIMIT {
        let hash = (word(i).wrapping_mul(2_654_435_761) >> 18) as usize;
        let candidate = table[hash] as usize;
        table[hash] = i as u32 + 1;
        if candidate > 0 && i - (candidate - 1) <= u16::MAX as usize && word(candidate - 1) == word(i) {
            let from = candidate - 1;
            let mut len = MIN_MATCH;
            while i + len < n - LAST_LITERALS && input[from + len] == input[i + len] {
                len += 1;
            }
            lz4_sequence(&mut out, &input[anchor..i], Some(((i - from) as u16, len - MIN_MATCH)));
            i += len;
            anchor = i;
        } else {
            i += 1;
        }
    }
    lz4_sequence(&mut out, &input[anchor..], None);
    out
}

fn lz4_sequence(out: &mut Vec<u8>, literals: &[u8], matched: Option<(u16, usize)>) {
    let extra = matched.map_or(0, |(_, extra)| extra);
    out.push(((literals.len().min(15) as u8) << 4) | extra.min(15) as u8);
    lz4_length(out, literals.len());
    out.extend_from_slice(literals);
    if let Some((offset, extra)) = matched {
        out.extend_from_slice(&offset.to_le_bytes());
        lz4_length(out, extra);
    }
}

fn lz4_length(out: &mut Vec<u8>, len: usize) {
    if len >= 15 {
        let mut rest = len - 15;
        while rest >= 255 {
            out.push(255);
            rest -= 255;
        }
        out.push(rest as u8);
    }
}

/// Decompresses one LZ4 block of known size (for readers of these files).
pub fn lz4_decompress(input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(size);
    let mut i = 0;
    let byte = |at: usize| input.get(at).copied().ok_or_else(|| "truncated LZ4 block".to_string());
    let length = |i: &mut usize, mut len: usize| -> Result<usize, String> {
        if len == 15 {
            loop {
                let b = byte(*i)?;
                *i += 1;
                len += b as usize;
                if b != 255 {
                    break;
                }
            }
        }
        Ok(len)
    };
    while i < input.len() {
        let token = byte(i)?;
        i += 1;
        let literals = length(&mut i, (token >> 4) as usize)?;
        out.extend_from_slice(input.get(i..i + literals).ok_or("truncated LZ4 literals")?);
        i += literals;
        if i == input.len() {
            break;
        }
        let offset = u16::from_le_bytes([byte(i)?, byte(i + 1)?]) as usize;
        i += 2;
        let len = length(&mut i, (token & 15) as usize)? + 4;
        if offset == 0 || offset > out.len() {
            return Err("bad LZ4 match offset".into());
        }
        let start = out.len() - offset;
        for k in 0..len {
            out.push(out[start + k]);
        }
    }
    if out.len() != size {
        return Err(format!("LZ4 block is {} bytes, expected {size}", out.len()));
    }
    Ok(out)
}

// --- hashes -----------------------------------------------------------------------------------

/// XXH32 (the RRD stream footer's checksum).
pub fn xxh32(data: &[u8], seed: u32) -> u32 {
    const P1: u32 = 0x9E37_79B1;
    const P2: u32 = 0x85EB_CA77;
    const P3: u32 = 0xC2B2_AE3D;
    const P4: u32 = 0x27D4_EB2F;
    const P5: u32 = 0x1656_67B1;
    let round = |acc: u32, lane: u32| acc.wrapping_add(lane.wrapping_mul(P2)).rotate_left(13).wrapping_mul(P1);
    let word = |b: &[u8]| u32::from_le_bytes(b[..4].try_into().expect("4 bytes"));
    let mut rest = data;
    let mut h = if data.len() >= 16 {
        let mut v = [seed.wrapping_add(P1).wrapping_add(P2), seed.wrapping_add(P2), seed, seed.wrapping_sub(P1)];
        while rest.len() >= 16 {
            for (i, lane) in v.iter_mut().enumerate() {
                *lane = round(*lane, word(&rest[4 * i..]));
            }
            rest = &rest[16..];
        }
        v[0].rotate_left(1).wrapping_add(v[1].rotate_left(7)).wrapping_add(v[2].rotate_left(12)).wrapping_add(v[3].rotate_left(18))
    } else {
        seed.wrapping_add(P5)
    };
    h = h.wrapping_add(data.len() as u32);
    while rest.len() >= 4 {
        h = h.wrapping_add(word(rest).wrapping_mul(P3)).rotate_left(17).wrapping_mul(P4);
        rest = &rest[4..];
    }
    for &byte in rest {
        h = h.wrapping_add((byte as u32).wrapping_mul(P5)).rotate_left(11).wrapping_mul(P1);
    }
    h ^= h >> 15;
    h = h.wrapping_mul(P2);
    h ^= h >> 13;
    h = h.wrapping_mul(P3);
    h ^ (h >> 16)
}

/// XXH64 (Rerun hashes application ids it has to normalise with it, seed 0).
pub fn xxh64(data: &[u8], seed: u64) -> u64 {
    const P1: u64 = 0x9E37_79B1_85EB_CA87;
    const P2: u64 = 0xC2B2_AE3D_27D4_EB4F;
    const P3: u64 = 0x1656_67B1_9E37_79F9;
    const P4: u64 = 0x85EB_CA77_C2B2_AE63;
    const P5: u64 = 0x27D4_EB2F_1656_67C5;
    let round = |acc: u64, lane: u64| acc.wrapping_add(lane.wrapping_mul(P2)).rotate_left(31).wrapping_mul(P1);
    let merge = |acc: u64, lane: u64| (acc ^ round(0, lane)).wrapping_mul(P1).wrapping_add(P4);
    let word64 = |b: &[u8]| u64::from_le_bytes(b[..8].try_into().expect("8 bytes"));
    let mut rest = data;
    let mut h = if data.len() >= 32 {
        let mut v = [seed.wrapping_add(P1).wrapping_add(P2), seed.wrapping_add(P2), seed, seed.wrapping_sub(P1)];
        while rest.len() >= 32 {
            for (i, lane) in v.iter_mut().enumerate() {
                *lane = round(*lane, word64(&rest[8 * i..]));
            }
            rest = &rest[32..];
        }
        let mut h = v[0].rotate_left(1).wrapping_add(v[1].rotate_left(7)).wrapping_add(v[2].rotate_left(12)).wrapping_add(v[3].rotate_left(18));
        for lane in v {
            h = merge(h, lane);
        }
        h
    } else {
        seed.wrapping_add(P5)
    };
    h = h.wrapping_add(data.len() as u64);
    while rest.len() >= 8 {
        h = (h ^ round(0, word64(rest))).rotate_left(27).wrapping_mul(P1).wrapping_add(P4);
        rest = &rest[8..];
    }
    if rest.len() >= 4 {
        let word = u32::from_le_bytes(rest[..4].try_into().expect("4 bytes")) as u64;
        h = (h ^ word.wrapping_mul(P1)).rotate_left(23).wrapping_mul(P2).wrapping_add(P3);
        rest = &rest[4..];
    }
    for &byte in rest {
        h = (h ^ (byte as u64).wrapping_mul(P5)).rotate_left(11).wrapping_mul(P1);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(P2);
    h ^= h >> 29;
    h = h.wrapping_mul(P3);
    h ^ (h >> 32)
}

/// SHA-256 (the RRD manifest carries one of its sorbet schema).
pub fn sha256(data: &[u8]) -> [u8; 32] {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98,
        0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786,
        0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8,
        0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13,
        0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819,
        0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a,
        0x5b9cca4f, 0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19];
    let mut message = data.to_vec();
    message.push(0x80);
    while message.len() % 64 != 56 {
        message.push(0);
    }
    message.extend_from_slice(&((data.len() as u64) * 8).to_be_bytes());
    for block in message.chunks_exact(64) {
        let mut w = [0u32; 64];
        for (i, word) in block.chunks_exact(4).enumerate() {
            w[i] = u32::from_be_bytes(word.try_into().expect("4 bytes"));
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16].wrapping_add(s0).wrapping_add(w[i - 7]).wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for i in 0..64 {
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh.wrapping_add(s1).wrapping_add(ch).wrapping_add(K[i]).wrapping_add(w[i]);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            (hh, g, f, e, d, c, b, a) = (g, f, e, d.wrapping_add(t1), c, b, a, t1.wrapping_add(t2));
        }
        for (state, value) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *state = state.wrapping_add(value);
        }
    }
    let mut out = [0u8; 32];
    for (chunk, word) in out.chunks_exact_mut(4).zip(h) {
        chunk.copy_from_slice(&word.to_be_bytes());
    }
    out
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
