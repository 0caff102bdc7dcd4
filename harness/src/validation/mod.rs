//! Validation against field data: the Kulluk ([`kulluk`]) and its known failures
//! ([`kulluk_known`]).

pub mod kulluk;
pub mod kulluk_known;
