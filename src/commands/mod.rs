//! One module per command: its arguments, the one library call, and what it prints.

pub mod bench;
pub mod check;
pub mod demo;
pub mod ikfk;
pub mod info;
pub mod jointmap;
pub mod map;
pub mod render;
pub mod robots;
pub mod sweep;
pub mod traj;
