//! tma-global-motion-planner
