//! The readers' tunables: how much of a file is read and parsed at a time.

/// Bytes of text parsed per parallel task.
pub const PARSE_CHUNK: usize = 1 << 20;

/// Bytes of text read and parsed at a time.
pub const READ_BLOCK: usize = 64 << 20;
