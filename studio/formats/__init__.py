"""The files the studio reads and writes: task, program, autosave, recording and script, each versioned."""
