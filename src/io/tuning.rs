//! The readers' tunables: how much of a file is read and parsed at a time.

/// Bytes of text parsed per parallel task.
pub const PARSE_CHUNK: usize = 1 << 20;

/// Bytes of text read and parsed at a time: sixteen tasks for the threads,
/// and little beside the points themselves (a million points are 60 MB of
/// text and 24 MB parsed), so reading is never a run's peak.
pub const READ_BLOCK: usize = 16 << 20;
