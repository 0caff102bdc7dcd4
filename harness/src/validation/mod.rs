//! Validation against field data: the Kulluk ([`kulluk`]).

pub mod kulluk;
