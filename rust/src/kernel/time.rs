//! Time response (placeholder; filled by the dynamics work).
