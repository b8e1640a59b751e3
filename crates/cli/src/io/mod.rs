//! Input/output shared by the commands.

pub mod atomic;
pub mod campaign;
pub mod params;
pub mod ssv;
pub mod table;
