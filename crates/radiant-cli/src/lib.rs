//! The command layer the `radiant` program shares with other front ends
//! (the Python bindings, `crates/radiant-py`): which form-factor engine a
//! method name builds, the size checks before the work, and how failures
//! are classified (bad input, stopped) and worded. Sharing them keeps every
//! front end's results and messages identical to the command line's.

pub mod engines;
pub mod failure;
pub mod preflight;
pub mod render_request;
