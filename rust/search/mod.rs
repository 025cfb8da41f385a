//! End-effector searches among inflated convex obstacles (paper §2): the traditional
//! 26-connected grid A* (the baseline of Tables II and V), the improved A* that jumps to key
//! nodes on the edges of an obstacle's front faces (Eq. 4-5), and the line-of-sight shortcut
//! (the local path optimisation of Fig. 4) they share. The improved A* runs over the scene's
//! site graph (the key nodes' possible places, worked out once per scene: site_graph.rs,
//! astar_sites.rs) on scenes of up to 48 obstacles, and as the key-node search itself
//! (astar_key_nodes.rs, [`key_node_astar`]) on larger ones and for scenes searched once.

mod astar_grid;
mod astar_key_nodes;
mod astar_sites;
mod goal_shadow;
mod result;
mod scene_cache;
mod shortcut;
mod site_graph;
mod util;

#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_cache;
#[cfg(test)]
mod tests_reliability;

pub use astar_grid::grid_astar;
pub use astar_key_nodes::{
    improved_astar, key_node_astar, DEDUPE_TOL, HEURISTIC_WEIGHT, KEY_NODE_PUSH, KEY_NODE_SNAP,
    MAX_OBSTACLES_PER_EXPANSION,
};
pub use result::{SearchResult, SearchSettings, SearchStatus};
pub use scene_cache::{SearchCache, SearchCacheSlot};
pub use shortcut::{count_turns, path_length, shortcut_path};
