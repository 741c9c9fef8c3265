//! The readers' tunables: how much of a file is read and parsed at a time.

/// Bytes of text parsed per parallel task.
pub const PARSE_CHUNK: usize = 1 << 20;

/// Bytes of text read and parsed at a time: sixteen tasks for the threads,
/// and little beside the points themselves (a million points are 60 MB of
/// text and 24 MB parsed), so reading is never a run's peak.
pub const READ_BLOCK: usize = 16 << 20;

/// The longest line a text reader takes, in bytes. The longest line a
/// format here has is an extended XYZ comment line with its properties and
/// lattice (a few hundred bytes); a megabyte without a newline is not
/// text of these formats, and is refused before more of it is read.
pub const MAX_LINE: usize = 1 << 20;

/// Bytes of a whole-file text read at a time, each block checked before
/// the next is read.
pub const TEXT_BLOCK: usize = 1 << 20;

/// The most characters of the input a message quotes.
pub const QUOTE_CHARS: usize = 80;
