//! The little of Arrow IPC (columnar format 1.x, metadata version V5) that a Rerun blueprint needs:
//! a schema, one record batch and the end-of-stream marker, for the handful of types Rerun's
//! blueprint components use. Written by hand (a small FlatBuffers builder) so that the build does
//! not pull in the `arrow` crates.
//!
//! Format: <https://arrow.apache.org/docs/format/Columnar.html#serialization-and-interprocess-communication-ipc>
//! (`Schema.fbs`, `Message.fbs`). Every message is `0xFFFFFFFF`, the metadata length, the
//! FlatBuffers `Message` (padded to 8 bytes), then the body (each buffer padded to 8 bytes).

/// An Arrow data type (the subset used here).
#[derive(Clone, Debug, PartialEq)]
pub enum DataType {
    Bool,
    UInt8,
    UInt32,
    UInt64,
    Int64,
    Float32,
    Float64,
    Utf8,
    FixedSizeBinary(i32),
    List(Box<Field>),
    FixedSizeList(Box<Field>, i32),
    Struct(Vec<Field>),
}

/// A named, typed column (or child) with its metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub name: String,
    pub data_type: DataType,
    pub nullable: bool,
    pub metadata: Vec<(String, String)>,
}

impl Field {
    pub fn new(name: impl Into<String>, data_type: DataType, nullable: bool) -> Self {
        Field { name: name.into(), data_type, nullable, metadata: Vec::new() }
    }

    pub fn with_metadata(mut self, metadata: &[(&str, &str)]) -> Self {
        self.metadata = metadata.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        self.metadata.sort();
        self
    }

    fn children(&self) -> &[Field] {
        match &self.data_type {
            DataType::List(child) | DataType::FixedSizeList(child, _) => std::slice::from_ref(child.as_ref()),
            DataType::Struct(children) => children,
            _ => &[],
        }
    }
}

/// A column's data: length, validity (None: no nulls), the type's buffers after the validity
/// bitmap, and child arrays — the layout of the IPC body, depth first.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub len: usize,
    pub validity: Option<Vec<bool>>,
    pub buffers: Vec<Vec<u8>>,
    pub children: Vec<Array>,
}

impl Array {
    fn leaf(len: usize, buffers: Vec<Vec<u8>>) -> Self {
        Array { len, validity: None, buffers, children: Vec::new() }
    }

    pub fn utf8<S: AsRef<str>>(values: &[S]) -> Self {
        let mut offsets = Vec::with_capacity(4 * (values.len() + 1));
        let mut data = Vec::new();
        offsets.extend_from_slice(&0i32.to_le_bytes());
        for value in values {
            data.extend_from_slice(value.as_ref().as_bytes());
            offsets.extend_from_slice(&(data.len() as i32).to_le_bytes());
        }
        Array::leaf(values.len(), vec![offsets, data])
    }

    pub fn u8s(values: &[u8]) -> Self {
        Array::leaf(values.len(), vec![values.to_vec()])
    }

    pub fn u32s(values: &[u32]) -> Self {
        Array::leaf(values.len(), vec![values.iter().flat_map(|v| v.to_le_bytes()).collect()])
    }

    pub fn u64s(values: &[u64]) -> Self {
        Array::leaf(values.len(), vec![values.iter().flat_map(|v| v.to_le_bytes()).collect()])
    }

    pub fn i64s(values: &[i64]) -> Self {
        Array::leaf(values.len(), vec![values.iter().flat_map(|v| v.to_le_bytes()).collect()])
    }

    /// Int64 with nulls (`None`).
    pub fn i64s_nullable(values: &[Option<i64>]) -> Self {
        let mut array = Array::i64s(&values.iter().map(|v| v.unwrap_or(0)).collect::<Vec<_>>());
        if values.iter().any(Option::is_none) {
            array.validity = Some(values.iter().map(Option::is_some).collect());
        }
        array
    }

    pub fn f32s(values: &[f32]) -> Self {
        Array::leaf(values.len(), vec![values.iter().flat_map(|v| v.to_le_bytes()).collect()])
    }

    pub fn f64s(values: &[f64]) -> Self {
        Array::leaf(values.len(), vec![values.iter().flat_map(|v| v.to_le_bytes()).collect()])
    }

    pub fn bools(values: &[bool]) -> Self {
        Array::leaf(values.len(), vec![bitmap(values)])
    }

    pub fn fixed_binary(values: &[[u8; 16]]) -> Self {
        Array::leaf(values.len(), vec![values.concat()])
    }

    /// A list array of one row holding every value of `child`.
    pub fn one_row_list(child: Array) -> Self {
        let offsets = [0i32, child.len as i32].iter().flat_map(|v| v.to_le_bytes()).collect();
        Array { len: 1, validity: None, buffers: vec![offsets], children: vec![child] }
    }

    /// A fixed-size list array of `child.len / size` entries.
    pub fn fixed_size_list(child: Array, size: usize) -> Self {
        Array { len: child.len / size, validity: None, buffers: Vec::new(), children: vec![child] }
    }

    /// A struct array; `validity` None: every entry valid.
    pub fn structure(len: usize, children: Vec<Array>) -> Self {
        Array { len, validity: None, buffers: Vec::new(), children }
    }

    fn null_count(&self) -> usize {
        self.validity.as_ref().map_or(0, |v| v.iter().filter(|valid| !**valid).count())
    }
}

fn bitmap(values: &[bool]) -> Vec<u8> {
    let mut bits = vec![0u8; values.len().div_ceil(8)];
    for (i, _) in values.iter().enumerate().filter(|(_, set)| **set) {
        bits[i / 8] |= 1 << (i % 8);
    }
    bits
}

/// An IPC stream of the schema alone (plus end-of-stream), as Rerun stores a sorbet schema.
pub fn schema_stream(fields: &[Field], metadata: &[(String, String)]) -> Vec<u8> {
    let mut out = Vec::new();
    write_message(&mut out, &schema_message(fields, metadata), &[]);
    out.extend_from_slice(&[0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0]);
    out
}

/// An IPC stream: schema, one record batch of `num_rows` rows with `columns` (one per field, in
/// order), end-of-stream.
pub fn batch_stream(fields: &[Field], metadata: &[(String, String)], num_rows: usize, columns: &[Array]) -> Vec<u8> {
    assert_eq!(fields.len(), columns.len(), "one array per field");
    let mut out = Vec::new();
    write_message(&mut out, &schema_message(fields, metadata), &[]);
    let mut nodes = Vec::new();
    let mut buffers = Vec::new();
    let mut body = Vec::new();
    for column in columns {
        flatten(column, &mut nodes, &mut buffers, &mut body);
    }
    write_message(&mut out, &record_batch_message(num_rows, &nodes, &buffers, body.len()), &body);
    out.extend_from_slice(&[0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0]);
    out
}

/// Depth-first: one field node per array, its validity and type buffers, then its children.
fn flatten(array: &Array, nodes: &mut Vec<(i64, i64)>, buffers: &mut Vec<(i64, i64)>, body: &mut Vec<u8>) {
    nodes.push((array.len as i64, array.null_count() as i64));
    let validity = array.validity.as_ref().map(|v| bitmap(v)).unwrap_or_default();
    for buffer in std::iter::once(&validity).chain(&array.buffers) {
        buffers.push((body.len() as i64, buffer.len() as i64));
        body.extend_from_slice(buffer);
        body.resize(body.len().next_multiple_of(8), 0);
    }
    for child in &array.children {
        flatten(child, nodes, buffers, body);
    }
}

fn write_message(out: &mut Vec<u8>, metadata: &[u8], body: &[u8]) {
    let padded = (metadata.len() + 8).next_multiple_of(8) - 8;
    out.extend_from_slice(&[0xFF, 0xFF, 0xFF, 0xFF]);
    out.extend_from_slice(&(padded as i32).to_le_bytes());
    out.extend_from_slice(metadata);
    out.resize(out.len() + padded - metadata.len(), 0);
    out.extend_from_slice(body);
}

// --- FlatBuffers metadata -------------------------------------------------------------------

const METADATA_V5: i16 = 4;
const HEADER_SCHEMA: u8 = 1;
const HEADER_RECORD_BATCH: u8 = 3;

fn schema_message(fields: &[Field], metadata: &[(String, String)]) -> Vec<u8> {
    let mut fbb = Builder::default();
    let field_offsets: Vec<u32> = fields.iter().map(|f| build_field(&mut fbb, f)).collect();
    let fields_vec = fbb.offset_vector(&field_offsets);
    let metadata_vec = (!metadata.is_empty()).then(|| build_key_values(&mut fbb, metadata));
    fbb.start_table();
    fbb.slot_i16(0, 0); // endianness: Little
    fbb.slot_offset(1, fields_vec);
    if let Some(md) = metadata_vec {
        fbb.slot_offset(2, md);
    }
    let schema = fbb.end_table();
    message(fbb, HEADER_SCHEMA, schema, 0)
}

fn record_batch_message(num_rows: usize, nodes: &[(i64, i64)], buffers: &[(i64, i64)], body_len: usize) -> Vec<u8> {
    let mut fbb = Builder::default();
    let nodes_vec = fbb.pair_vector(nodes);
    let buffers_vec = fbb.pair_vector(buffers);
    fbb.start_table();
    fbb.slot_i64(0, num_rows as i64);
    fbb.slot_offset(1, nodes_vec);
    fbb.slot_offset(2, buffers_vec);
    let batch = fbb.end_table();
    message(fbb, HEADER_RECORD_BATCH, batch, body_len as i64)
}

fn message(mut fbb: Builder, header_type: u8, header: u32, body_len: i64) -> Vec<u8> {
    fbb.start_table();
    fbb.slot_i64(3, body_len);
    fbb.slot_offset(2, header);
    fbb.slot_i16(0, METADATA_V5);
    fbb.slot_u8(1, header_type);
    let root = fbb.end_table();
    fbb.finish(root)
}

fn build_key_values(fbb: &mut Builder, metadata: &[(String, String)]) -> u32 {
    let pairs: Vec<u32> = metadata
        .iter()
        .map(|(key, value)| {
            let key = fbb.string(key);
            let value = fbb.string(value);
            fbb.start_table();
            fbb.slot_offset(0, key);
            fbb.slot_offset(1, value);
            fbb.end_table()
        })
        .collect();
    fbb.offset_vector(&pairs)
}

fn build_field(fbb: &mut Builder, field: &Field) -> u32 {
    let name = fbb.string(&field.name);
    let (type_type, type_offset) = build_type(fbb, &field.data_type);
    let children: Vec<u32> = field.children().iter().map(|child| build_field(fbb, child)).collect();
    let children = fbb.offset_vector(&children);
    let metadata = (!field.metadata.is_empty()).then(|| build_key_values(fbb, &field.metadata));
    fbb.start_table();
    fbb.slot_offset(0, name);
    fbb.slot_offset(3, type_offset);
    fbb.slot_offset(5, children);
    if let Some(md) = metadata {
        fbb.slot_offset(6, md);
    }
    fbb.slot_u8(1, field.nullable as u8);
    fbb.slot_u8(2, type_type);
    fbb.end_table()
}

/// The `Type` union: (type id, table).
fn build_type(fbb: &mut Builder, data_type: &DataType) -> (u8, u32) {
    const INT: u8 = 2;
    const FLOATING_POINT: u8 = 3;
    const UTF8: u8 = 5;
    const BOOL: u8 = 6;
    const LIST: u8 = 12;
    const STRUCT: u8 = 13;
    const FIXED_SIZE_BINARY: u8 = 15;
    const FIXED_SIZE_LIST: u8 = 16;
    fbb.start_table();
    let id = match data_type {
        DataType::Bool => BOOL,
        DataType::Utf8 => UTF8,
        DataType::List(_) => LIST,
        DataType::Struct(_) => STRUCT,
        DataType::UInt8 | DataType::UInt32 | DataType::UInt64 | DataType::Int64 => {
            let (bits, signed) = match data_type {
                DataType::UInt8 => (8, false),
                DataType::UInt32 => (32, false),
                DataType::UInt64 => (64, false),
                _ => (64, true),
            };
            fbb.slot_i32(0, bits);
            fbb.slot_u8(1, signed as u8);
            INT
        }
        DataType::Float32 | DataType::Float64 => {
            fbb.slot_i16(0, if *data_type == DataType::Float32 { 1 } else { 2 }); // SINGLE, DOUBLE
            FLOATING_POINT
        }
        DataType::FixedSizeBinary(width) => {
            fbb.slot_i32(0, *width);
            FIXED_SIZE_BINARY
        }
        DataType::FixedSizeList(_, size) => {
            fbb.slot_i32(0, *size);
            FIXED_SIZE_LIST
        }
    };
    (id, fbb.end_table())
}

/// A minimal FlatBuffers builder. Like the reference builders it writes back to front: objects
/// are created children first, and an offset is "bytes from the end of the buffer". The bytes
/// are kept reversed and turned around by [`Builder::finish`].
#[derive(Default)]
struct Builder {
    reversed: Vec<u8>,
    min_align: usize,
    table_start: u32,
    slots: Vec<(u16, u32)>,
}

impl Builder {
    fn offset(&self) -> u32 {
        self.reversed.len() as u32
    }

    /// Pads so that after `additional` more bytes the buffer is `size`-aligned.
    fn prep(&mut self, size: usize, additional: usize) {
        self.min_align = self.min_align.max(size);
        let pad = (size - (self.reversed.len() + additional) % size) % size;
        self.reversed.resize(self.reversed.len() + pad, 0);
    }

    /// Bytes in address order, written in front of what is there.
    fn push(&mut self, bytes: &[u8]) {
        self.reversed.extend(bytes.iter().rev());
    }

    fn push_scalar<const N: usize>(&mut self, le: [u8; N]) -> u32 {
        self.prep(N, 0);
        self.push(&le);
        self.offset()
    }

    fn push_uoffset(&mut self, target: u32) -> u32 {
        self.prep(4, 0);
        let value = self.offset() + 4 - target;
        self.push(&value.to_le_bytes());
        self.offset()
    }

    fn string(&mut self, s: &str) -> u32 {
        self.prep(4, s.len() + 1);
        self.push(&[0]);
        self.push(s.as_bytes());
        self.push_scalar((s.len() as u32).to_le_bytes())
    }

    fn offset_vector(&mut self, targets: &[u32]) -> u32 {
        self.prep(4, 4 * targets.len());
        for &target in targets.iter().rev() {
            self.push_uoffset(target);
        }
        self.push_scalar((targets.len() as u32).to_le_bytes())
    }

    /// A vector of structs of two int64 (`FieldNode`, `Buffer`).
    fn pair_vector(&mut self, pairs: &[(i64, i64)]) -> u32 {
        self.prep(8, 16 * pairs.len());
        for &(first, second) in pairs.iter().rev() {
            self.push(&second.to_le_bytes());
            self.push(&first.to_le_bytes());
        }
        self.push_scalar((pairs.len() as u32).to_le_bytes())
    }

    fn start_table(&mut self) {
        assert!(self.slots.is_empty(), "tables do not nest while being built");
        self.table_start = self.offset();
    }

    fn slot_u8(&mut self, slot: u16, value: u8) {
        let at = self.push_scalar([value]);
        self.slots.push((slot, at));
    }

    fn slot_i16(&mut self, slot: u16, value: i16) {
        let at = self.push_scalar(value.to_le_bytes());
        self.slots.push((slot, at));
    }

    fn slot_i32(&mut self, slot: u16, value: i32) {
        let at = self.push_scalar(value.to_le_bytes());
        self.slots.push((slot, at));
    }

    fn slot_i64(&mut self, slot: u16, value: i64) {
        let at = self.push_scalar(value.to_le_bytes());
        self.slots.push((slot, at));
    }

    fn slot_offset(&mut self, slot: u16, target: u32) {
        let at = self.push_uoffset(target);
        self.slots.push((slot, at));
    }

    /// Writes the table's offset to its vtable, then the vtable just in front of it.
    fn end_table(&mut self) -> u32 {
        let table = self.push_scalar(0i32.to_le_bytes());
        let slots = std::mem::take(&mut self.slots);
        let count = slots.iter().map(|(slot, _)| *slot as usize + 1).max().unwrap_or(0);
        let mut entries = vec![0u16; count];
        for (slot, at) in slots {
            entries[slot as usize] = (table - at) as u16;
        }
        for entry in entries.iter().rev() {
            self.push_scalar(entry.to_le_bytes());
        }
        self.push_scalar(((table - self.table_start) as u16).to_le_bytes());
        let vtable = self.push_scalar(((4 + 2 * count) as u16).to_le_bytes());
        // The table starts with the signed distance back to its vtable (table − vtable).
        let soffset = ((vtable - table) as i32).to_le_bytes();
        for (k, byte) in soffset.iter().enumerate() {
            self.reversed[table as usize - 1 - k] = *byte;
        }
        table
    }

    fn finish(mut self, root: u32) -> Vec<u8> {
        self.prep(self.min_align.max(4), 4);
        self.push_uoffset(root);
        self.reversed.reverse();
        self.reversed
    }
}
