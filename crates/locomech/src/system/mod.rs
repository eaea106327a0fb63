//! The robots, as parameterised data. Each uses the generic engines of
//! [`connection`](crate::connection) and [`dynamics`](crate::dynamics).

pub mod wheeled_chain;
