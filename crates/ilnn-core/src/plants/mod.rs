//! Plants that need no simulator: the analytic two-link arm ([`analytic`]) and the conformance check every
//! plant passes ([`testing`]).

pub mod analytic;
pub mod testing;
