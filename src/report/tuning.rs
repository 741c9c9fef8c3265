//! The writers' tunables: how many rows a task formats, how many tasks a
//! batch holds in memory, and how far ahead rows are asked for.

/// Rows formatted per parallel task, and tasks per batch written at once.
pub const ROWS_PER_TASK: usize = 8192;

pub const TASKS_PER_BATCH: usize = 16;

/// How many rows ahead the writer asks for a row's facets (and twice as
/// many for its start): enough to cover a memory access's latency at some
/// 100 ns a row.
pub const PREFETCH_ROWS: usize = 8;
