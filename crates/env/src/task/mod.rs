//! The tasks beyond reaching (whose target and reward live in [`crate::sim`]): identification
//! ([`sysid`]: the prior over the identified quantities) and excitation for identification
//! ([`excite`]: the nominal robot and the least-squares estimator).

pub(crate) mod excite;
pub(crate) mod sysid;
