//! The link tree of a URDF: roots, leaves, the path between two links, poses at q = 0, and
//! which links make up each body of a chain.

use super::frames::Frame;
use super::{is_movable, origin};
use crate::error::SpecError;
use std::collections::HashMap;
use urdf_rs::{Joint, JointType, Link, Robot};

/// Links by name, and the joints between them.
pub(super) struct Tree<'a> {
    links: HashMap<&'a str, &'a Link>,
    /// Per link, the joint whose child it is.
    parent: HashMap<&'a str, &'a Joint>,
    /// Per link, the joints whose parent it is, in file order.
    children: HashMap<&'a str, Vec<&'a Joint>>,
    /// Link names in file order.
    order: Vec<&'a str>,
}

impl<'a> Tree<'a> {
    pub(super) fn new(robot: &'a Robot) -> Result<Self, SpecError> {
        let links: HashMap<&str, &Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        if links.len() < robot.links.len() {
            return Err(SpecError::invalid("urdf", "two links have the same name"));
        }
        let names: std::collections::HashSet<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
        if names.len() < robot.joints.len() {
            return Err(SpecError::invalid("urdf", "two joints have the same name"));
        }
        let (mut parent, mut children) = (HashMap::new(), HashMap::<&str, Vec<&Joint>>::new());
        for j in &robot.joints {
            for end in [&j.parent.link, &j.child.link] {
                if !links.contains_key(end.as_str()) {
                    return Err(SpecError::invalid(super::joint_path(j), format!("link {end:?} is not in the URDF")));
                }
            }
            if parent.insert(j.child.link.as_str(), j).is_some() {
                let reason = format!("link {:?} is the child of two joints (not a tree)", j.child.link);
                return Err(SpecError::invalid(super::joint_path(j), reason));
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let order = robot.links.iter().map(|l| l.name.as_str()).collect();
        let tree = Tree { links, parent, children, order };
        tree.check_acyclic()?;
        Ok(tree)
    }

    /// Refuses joints that form a loop. Each link's walk towards its root stops at the first
    /// link already known to reach one, so the whole check is linear in the links.
    fn check_acyclic(&self) -> Result<(), SpecError> {
        let mut reaches_root: std::collections::HashSet<&str> = std::collections::HashSet::new();
        for &link in &self.order {
            let (mut walk, mut at) = (Vec::new(), link);
            while !reaches_root.contains(at) {
                let Some(j) = self.parent.get(at) else { break };
                walk.push(at);
                if walk.len() > self.parent.len() {
                    let reason = format!("the joints form a loop through link {at:?} (not a tree)");
                    return Err(SpecError::invalid("urdf", reason));
                }
                at = j.parent.link.as_str();
            }
            reaches_root.extend(walk);
            reaches_root.insert(at);
        }
        Ok(())
    }

    /// The link `name`, or an error naming the argument `what` and the links there are.
    pub(super) fn link(&self, name: &str, what: &str) -> Result<&'a Link, SpecError> {
        self.links
            .get(name)
            .copied()
            .ok_or_else(|| SpecError::invalid(what, crate::error::unknown_message("link", name, &self.order)))
    }

    /// The only link that is no joint's child.
    pub(super) fn root(&self) -> Result<&'a str, SpecError> {
        let roots: Vec<&str> = self.order.iter().copied().filter(|l| !self.parent.contains_key(l)).collect();
        match roots.as_slice() {
            [one] => Ok(one),
            _ if self.order.is_empty() => Err(SpecError::invalid("urdf", "the URDF has no links")),
            _ => Err(SpecError::invalid(
                "base",
                format!("the URDF has {} root links {roots:?}: pass base=", roots.len()),
            )),
        }
    }

    fn kids(&self, link: &str) -> &[&'a Joint] {
        self.children.get(link).map_or(&[], Vec::as_slice)
    }

    /// The joints from `base` down to `link`, or None if `link` is not below `base`.
    fn joints_to(&self, base: &str, link: &'a str) -> Option<Vec<&'a Joint>> {
        let (mut path, mut at) = (Vec::new(), link);
        while at != base {
            let j = self.parent.get(at)?;
            path.push(*j);
            at = j.parent.link.as_str();
        }
        path.reverse();
        Some(path)
    }

    /// The joints from `base` to `tip`.
    pub(super) fn path(&self, base: &str, tip: &'a str) -> Result<Vec<&'a Joint>, SpecError> {
        self.joints_to(base, tip)
            .ok_or_else(|| SpecError::invalid("tip", format!("link {tip:?} is not below the base link {base:?}")))
    }

    /// The default tip: among the leaves below `base`, those whose chains have the most movable
    /// joints; if they all share those joints (they end at the same last movable joint and
    /// differ in fixed links only), the child of that joint. Linear in the links.
    pub(super) fn default_tip(&self, base: &'a str) -> Result<&'a str, SpecError> {
        // Per link below `base`: the movable joints above it and the last of them.
        let mut chain: HashMap<&str, (usize, Option<&Joint>)> = HashMap::from([(base, (0, None))]);
        let mut stack = vec![base];
        let mut leaves = Vec::new();
        while let Some(link) = stack.pop() {
            let (count, last) = chain[link];
            if self.kids(link).is_empty() {
                leaves.push(link);
            }
            for j in self.kids(link) {
                let below = if is_movable(j) { (count + 1, Some(*j)) } else { (count, last) };
                chain.insert(j.child.link.as_str(), below);
                stack.push(j.child.link.as_str());
            }
        }
        let most = leaves.iter().map(|l| chain[l].0).max().unwrap_or(0);
        if most == 0 {
            return Err(SpecError::invalid("urdf", format!("no movable joint below link {base:?}")));
        }
        let file_order: HashMap<&str, usize> = self.order.iter().enumerate().map(|(k, l)| (*l, k)).collect();
        let mut ends: Vec<&str> = leaves.into_iter().filter(|l| chain[l].0 == most).collect();
        ends.sort_by_key(|l| file_order[l]);
        let last = chain[ends[0]].1.expect("most > 0 movable joints");
        if ends.iter().all(|l| chain[l].1.is_some_and(|j| std::ptr::eq(j, last))) {
            return Ok(if ends.len() == 1 { ends[0] } else { last.child.link.as_str() });
        }
        Err(SpecError::invalid("tip", format!("the tree below {base:?} ends in {ends:?}: pass tip= one of them")))
    }

    /// Every link's pose at q = 0 below `base`, in `base`'s frame.
    pub(super) fn poses(&self, base: &'a str) -> HashMap<&'a str, Frame> {
        let mut poses = HashMap::from([(base, Frame::IDENTITY)]);
        let mut stack = vec![base];
        while let Some(link) = stack.pop() {
            let frame = poses[link];
            for j in self.kids(link) {
                poses.insert(j.child.link.as_str(), frame.compose(&origin(&j.origin)));
                stack.push(j.child.link.as_str());
            }
        }
        poses
    }

    /// The links of each body along `path` (one body per movable joint): the chain links from
    /// the joint's child up to the next movable joint, with the links hanging off them by fixed
    /// joints only; the tip's own subtree is left out.
    pub(super) fn bodies(&self, path: &[&'a Joint], tip: &str) -> Vec<Vec<&'a Link>> {
        let on_path: std::collections::HashSet<&str> = path.iter().map(|j| j.name.as_str()).collect();
        let mut bodies: Vec<Vec<&Link>> = Vec::new();
        for j in path {
            if is_movable(j) {
                bodies.push(Vec::new());
            }
            let Some(body) = bodies.last_mut() else { continue };
            let link = j.child.link.as_str();
            body.push(self.links[link]);
            if link == tip {
                continue;
            }
            let mut stack: Vec<&Joint> =
                self.kids(link).iter().copied().filter(|k| !on_path.contains(&k.name.as_str())).collect();
            while let Some(k) = stack.pop() {
                if k.joint_type == JointType::Fixed {
                    body.push(self.links[k.child.link.as_str()]);
                    stack.extend(self.kids(&k.child.link).iter().copied());
                }
            }
        }
        bodies
    }
}
