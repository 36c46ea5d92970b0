//! The motion profile (shared/MODEL.md 11.1, "Motion profile"): to be written.
