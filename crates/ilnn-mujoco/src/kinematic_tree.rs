//! Which joints move which body or site: the kinematic tree of a compiled model, from `body_parentid` and
//! `jnt_bodyid`. A frame moves with a joint when the joint sits on its body or on one of its ancestors.

use mujoco_rs::prelude::*;

/// The joints that move body `body`: those on it and on its ancestors, in id order.
pub fn joints_moving_body(model: &MjModel, body: usize) -> Vec<usize> {
    let mut chain = Vec::new();
    let mut b = body;
    // Bounded by the number of bodies: the tree has no cycle, the world (0) is every body's root.
    for _ in 0..model.ffi().nbody as usize {
        chain.push(b);
        if b == 0 {
            break;
        }
        b = model.body_parentid()[b] as usize;
    }
    (0..model.ffi().njnt as usize).filter(|&j| chain.contains(&(model.jnt_bodyid()[j] as usize))).collect()
}

/// The joints that move site `site` (those that move its body).
pub fn joints_moving_site(model: &MjModel, site: usize) -> Vec<usize> {
    joints_moving_body(model, model.site_bodyid()[site] as usize)
}
