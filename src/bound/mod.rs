//! (draft)
pub mod dual;
pub mod geometry;
pub mod inner;
pub mod prices;
