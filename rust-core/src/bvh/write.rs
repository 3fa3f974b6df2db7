//! Writing a motion back out as BVH, on the hierarchy it was read from: the same joints, OFFSETs,
//! channels and channel orders, with `Frame Time` from the motion's rate, so that Blender or any
//! BVH reader plays the walk on the skeleton the user brought.
//!
//! Each file channel is filled from the motion slot that [`Bvh::to_motion`] fills from it (the
//! first, where siblings carry copies of their parent's rotation); channels no slot comes from are
//! written as the conversion read them: a non-root joint's position channels as its rigid bone
//! (the first frame's place), a childless joint's rotation (which moves no point) as 0.
//!
//! A motion on a skeleton that came from no BVH (an ASF's) is written on the hierarchy
//! [`SkeletonLayout`] makes of it ([`write_skeleton_bvh`]).

use super::convert::{axis, Source};
use super::from_skeleton::SkeletonLayout;
use super::{channel_name, Bvh, Units};
use crate::amc::Motion;
use crate::skeleton::Skeleton;
use std::fmt::Write;

/// `motion` (in [`Bvh::to_skeleton`]'s layout of `layout`, lengths in metres) as BVH text in
/// `layout`'s hierarchy and `units`.
pub fn write_bvh(layout: &Bvh, units: Units, motion: &Motion) -> String {
    let m = units.metres_per_unit();
    let n = layout.channel_count();
    // For every file channel: the motion slot it is read from, or its constant value.
    let mut from: Vec<Option<(usize, Source)>> = vec![None; n];
    for (slot, s) in layout.sources().into_iter().enumerate() {
        let i = match s {
            Source::Rotation(i) | Source::Position(i, _) => i,
        };
        if let Some(x) = from.get_mut(i) {
            x.get_or_insert((slot, s));
        }
    }
    let first = layout.frame(0);
    let mut constant = vec![0.0; n];
    for (k, j) in layout.joints.iter().enumerate().skip(1) {
        let place = layout.local_offset(k, first);
        for (i, c) in j.channels.iter().enumerate() {
            if !c.is_rotation() {
                constant[j.first_channel + i] = place[axis(*c)];
            }
        }
    }
    let mut values = Vec::with_capacity(motion.frames * n);
    for f in 0..motion.frames {
        let row = motion.frame(f);
        values.extend(from.iter().enumerate().map(|(i, src)| match src {
            Some((slot, Source::Rotation(_))) => row[*slot].to_degrees(),
            Some((slot, Source::Position(_, offset))) => row[*slot] / m - offset,
            None => constant[i],
        }));
    }
    bvh_text(&Bvh {
        frames: motion.frames,
        frame_time: 1.0 / motion.fps,
        values,
        ..layout.clone()
    })
}

/// `motion` on any skeleton `s` (an ASF's) as BVH text on the hierarchy
/// [`SkeletonLayout`] makes of it, lengths in `units`.
pub fn write_skeleton_bvh(s: &Skeleton, units: Units, motion: &Motion) -> String {
    bvh_text(&SkeletonLayout::new(s, units).with_motion(s, units, motion))
}

/// A whole BVH file's text: the hierarchy, then the `MOTION` table as `b` holds it.
pub fn bvh_text(b: &Bvh) -> String {
    let n = b.channel_count();
    let mut o = String::with_capacity(b.frames * n * 10 + 4096);
    o.push_str("HIERARCHY\n");
    write_hierarchy(&mut o, b);
    let _ = writeln!(o, "MOTION\nFrames: {}", b.frames);
    let _ = writeln!(o, "Frame Time: {:.7}", b.frame_time);
    for f in 0..b.frames {
        for (i, v) in b.frame(f).unwrap_or(&[]).iter().enumerate() {
            if i > 0 {
                o.push(' ');
            }
            let _ = write!(o, "{}", compact(*v));
        }
        o.push('\n');
    }
    o
}

/// Six decimals, trailing zeros dropped ("-0" as "0").
fn compact(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The HIERARCHY block: joints nested by parent, in file order, a tab per level. Written with a
/// stack rather than by recursion, so that a deep file read in cannot overflow it.
fn write_hierarchy(o: &mut String, b: &Bvh) {
    let n = b.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, j) in b.joints.iter().enumerate().skip(1) {
        if let Some(p) = j.parent.filter(|&p| p < k) {
            children[p].push(k);
        }
    }
    // (joint, depth, opened): an opened joint's next visit closes its brace.
    let mut stack: Vec<(usize, usize, bool)> = if n > 0 { vec![(0, 0, false)] } else { vec![] };
    while let Some((k, depth, opened)) = stack.pop() {
        let pad = "\t".repeat(depth);
        if opened {
            let _ = writeln!(o, "{pad}}}");
            continue;
        }
        let j = &b.joints[k];
        let head = if k == 0 {
            format!("ROOT {}", j.name)
        } else if j.end_site {
            "End Site".to_string()
        } else {
            format!("JOINT {}", j.name)
        };
        let _ = writeln!(o, "{pad}{head}\n{pad}{{");
        let _ = writeln!(
            o,
            "{pad}\tOFFSET {} {} {}",
            compact(j.offset.x),
            compact(j.offset.y),
            compact(j.offset.z)
        );
        if !j.end_site && !j.channels.is_empty() {
            let names: Vec<&str> = j.channels.iter().map(|c| channel_name(*c)).collect();
            let _ = writeln!(o, "{pad}\tCHANNELS {} {}", names.len(), names.join(" "));
        }
        stack.push((k, depth, true));
        for &c in children[k].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
}
