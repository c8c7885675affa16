//! The paper spacecraft models (work in progress).
