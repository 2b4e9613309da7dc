//! tma-task-planner
