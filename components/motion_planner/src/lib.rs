//! tma-motion-planner
