//! The bounded-resource harness: every hostile case of the inventory (the
//! first round's scene files and the second round's cases of
//! `tests/hostile/`) run under a 2 GiB address-space limit
//! (`setrlimit(RLIMIT_AS)`) and a 60 s time limit; any abort, signal,
//! panic ("internal error", exit 101), hang, or changed input fails it,
//! as does a case whose expected refusal or result differs.

mod hostile;

#[test]
fn every_hostile_case_under_limits() {
    hostile::run_class("hostile-harness", None);
}
