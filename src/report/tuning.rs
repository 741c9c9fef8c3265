//! The writers' tunables: how many rows a task formats and how many
//! tasks a batch holds in memory.

/// Rows formatted per parallel task, and tasks per batch written at once.
pub const ROWS_PER_TASK: usize = 8192;

pub const TASKS_PER_BATCH: usize = 16;
