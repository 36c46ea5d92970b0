//! The inertial wrench and the zero-moment point (shared/MODEL.md 11.1): to be written.
