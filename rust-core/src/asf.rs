//! Reading and writing Acclaim ASF skeleton files, as the CMU database uses them.
//!
//! Sections: `:version`, `:name`, `:units` (`length L`, `angle deg|rad`, `mass`),
//! `:documentation`, `:root` (`order`, `axis`, `position`, `orientation`), `:bonedata`
//! (`begin … end` blocks with `id`, `name`, `direction`, `length`, `axis a b c XYZ`, `dof`,
//! `limits (lo hi)` one per dof, continuation lines holding only `(lo hi)`), `:hierarchy`
//! (`begin`, lines `parent child…`, `end`).

use crate::error::{clip, lines, number, Line, ParseError, ParseErrorKind as K};
use crate::limits::{name_too_long, MAX_BONES, MAX_BONE_M, MAX_POSITION_M};
use crate::skeleton::{compose, AngleUnit, Bone, Channel, Root, Skeleton};
use glam::DVec3;
use std::collections::HashMap;
use std::fmt::Write;

/// Parses an ASF file's text. `file` is the name used in error messages.
pub fn parse_asf(file: &str, text: &str) -> Result<Skeleton, ParseError> {
    crate::limits::check_file_size(file, text)?;
    Parser::new(file, text).parse()
}

struct RawBone {
    line: usize,
    name: Option<String>,
    id: Option<i64>,
    direction: Option<DVec3>,
    length: Option<f64>,
    axis: Option<([f64; 3], [Channel; 3])>,
    dofs: Vec<Channel>,
    limits: Vec<(f64, f64)>,
}

struct Parser<'a> {
    file: &'a str,
    lines: Vec<Line<'a>>,
    at: usize,
    last_line: usize,
}

impl<'a> Parser<'a> {
    fn new(file: &'a str, text: &'a str) -> Self {
        let lines: Vec<Line> = lines(text)
            .filter(|l| !l.tokens[0].starts_with('#'))
            .collect();
        Parser {
            file,
            last_line: text.lines().count().max(1),
            lines,
            at: 0,
        }
    }

    fn err(&self, line: usize, kind: K) -> ParseError {
        ParseError::new(self.file, line, kind)
    }

    fn expected(&self, line: usize, expected: &str, found: &str) -> ParseError {
        ParseError::expected(self.file, line, expected, found)
    }

    /// Past one of [`crate::limits`].
    fn too_large(&self, line: usize, what: &str, found: String, limit: String) -> ParseError {
        self.err(
            line,
            K::TooLarge {
                what: what.into(),
                found,
                limit,
            },
        )
    }

    fn num(&self, line: usize, what: &str, token: &str) -> Result<f64, ParseError> {
        number(self.file, line, what, token)
    }

    /// Exactly `n` numbers after the keyword of `l`.
    fn numbers<const N: usize>(&self, l: &Line, what: &str) -> Result<[f64; N], ParseError> {
        let vals = &l.tokens[1..];
        if vals.len() < N {
            return Err(self.expected(
                l.number,
                &format!("{N} numbers after '{}'", l.tokens[0]),
                &format!("{}", vals.len()),
            ));
        }
        let mut out = [0.0; N];
        for (o, t) in out.iter_mut().zip(vals) {
            *o = self.num(l.number, what, t)?;
        }
        Ok(out)
    }

    fn axis_order(&self, line: usize, token: &str) -> Result<[Channel; 3], ParseError> {
        let up = token.to_ascii_uppercase();
        let chars: Vec<char> = up.chars().collect();
        let mut out = [Channel::Rx; 3];
        let ok = chars.len() == 3
            && chars.iter().zip(out.iter_mut()).all(|(c, o)| {
                *o = match c {
                    'X' => Channel::Rx,
                    'Y' => Channel::Ry,
                    'Z' => Channel::Rz,
                    _ => return false,
                };
                true
            })
            && out[0] != out[1]
            && out[1] != out[2]
            && out[0] != out[2];
        if ok {
            Ok(out)
        } else {
            Err(self.expected(line, "an axis order such as XYZ", token))
        }
    }

    fn parse(mut self) -> Result<Skeleton, ParseError> {
        if self.lines.is_empty() {
            return Err(self.err(1, K::Empty));
        }
        let mut name = None;
        let mut length_multiplier = 1.0;
        let mut angle_unit = AngleUnit::Degrees;
        let mut root = None;
        let mut raw_bones: Option<Vec<RawBone>> = None;
        let mut hierarchy: Option<Vec<(usize, String, Vec<String>)>> = None;

        while self.at < self.lines.len() {
            let l = &self.lines[self.at];
            let (num, head) = (l.number, l.tokens[0]);
            if !head.starts_with(':') {
                return Err(self.expected(num, "a section such as ':bonedata'", head));
            }
            let rest: Vec<&str> = l.tokens[1..].to_vec();
            self.at += 1;
            match head {
                ":version" => {}
                ":name" => name = rest.first().map(|s| s.to_string()),
                ":units" => {
                    for i in self.section_lines() {
                        let l = &self.lines[i];
                        match l.tokens[0] {
                            "length" => {
                                let [v] = self.numbers::<1>(l, "the length unit")?;
                                // Metres are value / L × 0.0254: an L outside this range makes
                                // every length vanish or overflow.
                                if !(1e-6..=1e6).contains(&v) {
                                    return Err(self.expected(
                                        l.number,
                                        "a length unit between 1e-6 and 1e6",
                                        l.tokens[1],
                                    ));
                                }
                                length_multiplier = v;
                            }
                            "angle" => {
                                angle_unit = match l.tokens.get(1).map(|s| s.to_ascii_lowercase()) {
                                    Some(s) if s.starts_with("deg") => AngleUnit::Degrees,
                                    Some(s) if s.starts_with("rad") => AngleUnit::Radians,
                                    other => {
                                        return Err(self.expected(
                                            l.number,
                                            "'deg' or 'rad'",
                                            other.as_deref().unwrap_or("nothing"),
                                        ))
                                    }
                                }
                            }
                            "mass" => {}
                            other => {
                                return Err(self.err(
                                    l.number,
                                    K::UnknownField {
                                        name: other.into(),
                                        context: ":units".into(),
                                    },
                                ))
                            }
                        }
                    }
                }
                ":documentation" => {
                    self.section_lines();
                }
                ":root" => root = Some((num, self.parse_root(num)?)),
                ":bonedata" => raw_bones = Some(self.parse_bonedata()?),
                ":hierarchy" => hierarchy = Some(self.parse_hierarchy(num)?),
                other => {
                    return Err(self.err(num, K::UnknownSection { name: other.into() }));
                }
            }
        }
        let last = self.last_line;
        let (root_line, mut root) = root.ok_or_else(|| {
            self.err(
                last,
                K::MissingSection {
                    name: ":root".into(),
                },
            )
        })?;
        // The units hold for the whole file, wherever `:units` stands: the root is converted
        // once they are all read (as the bones are).
        root.position *= crate::skeleton::METRES_PER_INCH / length_multiplier;
        root.axis_rotation = euler(root.axis_order, root.orientation_values, angle_unit);
        if !within(root.position, MAX_POSITION_M) {
            return Err(self.too_large(
                root_line,
                "the root position",
                format!("{:.3e} m from the origin", root.position.length()),
                format!("{MAX_POSITION_M:.0e} m (check ':units length')"),
            ));
        }
        let raw_bones = raw_bones.ok_or_else(|| {
            self.err(
                last,
                K::MissingSection {
                    name: ":bonedata".into(),
                },
            )
        })?;
        let hierarchy = hierarchy.ok_or_else(|| {
            self.err(
                last,
                K::MissingSection {
                    name: ":hierarchy".into(),
                },
            )
        })?;
        let skeleton_name = name.unwrap_or_else(|| {
            std::path::Path::new(self.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        self.assemble(
            skeleton_name,
            length_multiplier,
            angle_unit,
            root,
            raw_bones,
            hierarchy,
        )
    }

    /// The lines up to the next `:section` line.
    fn section_lines(&mut self) -> std::ops::Range<usize> {
        let start = self.at;
        while self.at < self.lines.len() && !self.lines[self.at].tokens[0].starts_with(':') {
            self.at += 1;
        }
        start..self.at
    }

    /// The `:root` section, its position and orientation as the file gives them (the caller
    /// converts them once the units are known).
    fn parse_root(&mut self, line: usize) -> Result<Root, ParseError> {
        let mut order = None;
        let mut axis = None;
        let mut position = DVec3::ZERO;
        let mut orientation = [0.0; 3];
        for i in self.section_lines() {
            let l = &self.lines[i];
            let num = l.number;
            match l.tokens[0] {
                "order" => {
                    let mut chans = Vec::new();
                    for t in &l.tokens[1..] {
                        let c = Channel::parse(t).ok_or_else(|| {
                            self.expected(num, "a root channel (TX TY TZ RX RY RZ)", t)
                        })?;
                        if chans.contains(&c) {
                            return Err(self.expected(num, "each root channel once", t));
                        }
                        chans.push(c);
                    }
                    order = Some(chans);
                }
                "axis" => {
                    let t = l.tokens.get(1).copied().unwrap_or("nothing");
                    axis = Some(self.axis_order(num, t)?);
                }
                "position" => {
                    let v = self.numbers::<3>(l, "the root position")?;
                    position = DVec3::from_array(v);
                }
                "orientation" => orientation = self.numbers::<3>(l, "the root orientation")?,
                other => {
                    return Err(self.err(
                        num,
                        K::UnknownField {
                            name: other.into(),
                            context: ":root".into(),
                        },
                    ))
                }
            }
        }
        let order = order.ok_or_else(|| self.expected(line, "an 'order' line in :root", "none"))?;
        let axis_order = axis.unwrap_or([Channel::Rx, Channel::Ry, Channel::Rz]);
        Ok(Root {
            order,
            axis_order,
            position,
            orientation_values: orientation,
            axis_rotation: glam::DQuat::IDENTITY,
        })
    }

    fn parse_bonedata(&mut self) -> Result<Vec<RawBone>, ParseError> {
        let mut bones = Vec::new();
        let mut current: Option<RawBone> = None;
        // Continuation lines of `limits` hold only `(lo hi)`.
        let mut in_limits = false;
        while self.at < self.lines.len() {
            let l = &self.lines[self.at];
            if l.tokens[0].starts_with(':') {
                break;
            }
            self.at += 1;
            let num = l.number;
            let head = l.tokens[0];
            if head == "begin" {
                if current.is_some() {
                    return Err(self.expected(num, "'end' before the next 'begin'", "begin"));
                }
                if bones.len() >= MAX_BONES {
                    return Err(self.too_large(
                        num,
                        "the skeleton",
                        format!("more than {MAX_BONES} bones"),
                        format!("{MAX_BONES} bones"),
                    ));
                }
                current = Some(RawBone {
                    line: num,
                    name: None,
                    id: None,
                    direction: None,
                    length: None,
                    axis: None,
                    dofs: Vec::new(),
                    limits: Vec::new(),
                });
                in_limits = false;
                continue;
            }
            let Some(bone) = current.as_mut() else {
                return Err(self.expected(num, "'begin'", head));
            };
            if head == "end" {
                bones.push(current.take().unwrap());
                continue;
            }
            if head.starts_with('(') && in_limits {
                let lim = self.limit_pairs(num, &l.tokens)?;
                bone.limits.extend(lim);
                continue;
            }
            in_limits = false;
            match head {
                "id" => {
                    let [v] = self.numbers::<1>(l, "the bone id")?;
                    bone.id = Some(v as i64);
                }
                "name" => {
                    let n = l
                        .tokens
                        .get(1)
                        .ok_or_else(|| self.expected(num, "a bone name", "nothing"))?;
                    if let Some((found, limit)) = name_too_long(n) {
                        return Err(self.too_large(num, "the bone's name", found, limit));
                    }
                    bone.name = Some(n.to_string());
                }
                "direction" => {
                    let v = DVec3::from_array(self.numbers::<3>(l, "the bone direction")?);
                    // Scaled by its largest component first: |v| of a direction such as
                    // 1e200 0 0 overflows, and normalising it would lose the bone's extent.
                    let big = v.abs().max_element();
                    let unit = (v / big).normalize_or_zero();
                    if big == 0.0 || unit.length_squared() < 0.5 || v.length() < 1e-9 {
                        let found = l.tokens[1..].join(" ");
                        return Err(self.expected(
                            num,
                            "a direction of length 1e-9 or more",
                            &found,
                        ));
                    }
                    bone.direction = Some(unit);
                }
                "length" => {
                    let [v] = self.numbers::<1>(l, "the bone length")?;
                    if v < 0.0 {
                        return Err(self.expected(num, "a length of 0 or more", l.tokens[1]));
                    }
                    bone.length = Some(v);
                }
                "axis" => {
                    let vals = self.numbers::<3>(l, "the bone axis")?;
                    let order_tok = l.tokens.get(4).copied().unwrap_or("nothing");
                    let order = self.axis_order(num, order_tok)?;
                    bone.axis = Some((vals, order));
                }
                "dof" => {
                    for t in &l.tokens[1..] {
                        let c = Channel::parse(t)
                            .ok_or_else(|| self.expected(num, "a dof (rx ry rz)", t))?;
                        if !c.is_rotation() {
                            return Err(self.err(
                                num,
                                K::UnsupportedDof {
                                    name: t.to_string(),
                                },
                            ));
                        }
                        if bone.dofs.contains(&c) {
                            return Err(self.expected(num, "each dof once", t));
                        }
                        bone.dofs.push(c);
                    }
                    if l.tokens.len() == 1 {
                        return Err(self.expected(num, "at least one dof after 'dof'", "nothing"));
                    }
                }
                "limits" => {
                    let lim = self.limit_pairs(num, &l.tokens[1..])?;
                    bone.limits.extend(lim);
                    in_limits = true;
                }
                "bodymass" | "cofmass" => {}
                other => {
                    return Err(self.err(
                        num,
                        K::UnknownField {
                            name: other.into(),
                            context: "a bone".into(),
                        },
                    ))
                }
            }
        }
        if let Some(b) = current {
            return Err(self.expected(b.line, "'end' closing this bone", "the end of :bonedata"));
        }
        Ok(bones)
    }

    /// `(lo hi)` pairs, tolerant of spacing such as `( -160.0 20.0 )`.
    fn limit_pairs(&self, line: usize, tokens: &[&str]) -> Result<Vec<(f64, f64)>, ParseError> {
        let joined = tokens.join(" ");
        let cleaned = joined.replace('(', " ( ").replace(')', " ) ");
        let parts: Vec<&str> = cleaned.split_whitespace().collect();
        let mut out = Vec::new();
        let mut i = 0;
        while i < parts.len() {
            if parts.get(i) != Some(&"(") || parts.get(i + 3) != Some(&")") {
                return Err(self.expected(line, "limits as (lo hi)", &joined));
            }
            let lo = limit_value(parts[i + 1]);
            let hi = limit_value(parts[i + 2]);
            match (lo, hi) {
                (Some(lo), Some(hi)) if lo <= hi => out.push((lo, hi)),
                (Some(_), Some(_)) => {
                    return Err(self.expected(
                        line,
                        "a lower limit no larger than the upper",
                        &joined,
                    ))
                }
                _ => {
                    return Err(self.err(
                        line,
                        K::NotANumber {
                            what: "a limit".into(),
                            found: joined.clone(),
                        },
                    ))
                }
            }
            i += 4;
        }
        Ok(out)
    }

    fn parse_hierarchy(
        &mut self,
        line: usize,
    ) -> Result<Vec<(usize, String, Vec<String>)>, ParseError> {
        let mut out = Vec::new();
        let mut begun = false;
        let mut ended = false;
        for i in self.section_lines() {
            let l = &self.lines[i];
            match l.tokens[0] {
                "begin" if !begun => begun = true,
                "end" if begun && !ended => ended = true,
                t if !begun || ended => {
                    return Err(self.expected(
                        l.number,
                        if ended { "a new section" } else { "'begin'" },
                        t,
                    ))
                }
                parent => out.push((
                    l.number,
                    parent.to_string(),
                    l.tokens[1..].iter().map(|s| s.to_string()).collect(),
                )),
            }
        }
        if !begun || !ended {
            return Err(self.expected(line, "':hierarchy' with 'begin' … 'end'", "no 'end'"));
        }
        Ok(out)
    }

    fn assemble(
        &self,
        name: String,
        length_multiplier: f64,
        angle_unit: AngleUnit,
        root: Root,
        raw: Vec<RawBone>,
        hierarchy: Vec<(usize, String, Vec<String>)>,
    ) -> Result<Skeleton, ParseError> {
        let to_m = crate::skeleton::METRES_PER_INCH / length_multiplier;
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut bones = Vec::with_capacity(raw.len());
        for b in raw {
            let name = b
                .name
                .ok_or_else(|| self.expected(b.line, "a 'name' line in this bone", "none"))?;
            if name == "root" || index.contains_key(&name) {
                return Err(self.err(b.line, K::DuplicateBone { name }));
            }
            let direction = b.direction.ok_or_else(|| {
                self.expected(
                    b.line,
                    format!("a 'direction' line in bone '{name}'").as_str(),
                    "none",
                )
            })?;
            let length = b.length.ok_or_else(|| {
                self.expected(
                    b.line,
                    format!("a 'length' line in bone '{name}'").as_str(),
                    "none",
                )
            })?;
            let (axis_values, axis_order) = b
                .axis
                .unwrap_or(([0.0; 3], [Channel::Rx, Channel::Ry, Channel::Rz]));
            if !b.limits.is_empty() && b.limits.len() != b.dofs.len() {
                return Err(self.expected(
                    b.line,
                    &format!("one limit per dof in bone '{name}' ({})", b.dofs.len()),
                    &format!("{} limits", b.limits.len()),
                ));
            }
            let limits = if b.limits.is_empty() {
                vec![(f64::NEG_INFINITY, f64::INFINITY); b.dofs.len()]
            } else {
                b.limits
                    .iter()
                    .map(|&(lo, hi)| (angle_unit.to_radians(lo), angle_unit.to_radians(hi)))
                    .collect()
            };
            if (length * to_m).is_nan() || length * to_m > MAX_BONE_M {
                return Err(self.too_large(
                    b.line,
                    &format!("bone '{}'", clip(&name)),
                    format!("{:.3e} m long", length * to_m),
                    format!("{MAX_BONE_M:.0} m a bone (check ':units length')"),
                ));
            }
            index.insert(name.clone(), bones.len());
            bones.push(Bone {
                name,
                id: b.id,
                direction,
                length: length * to_m,
                axis_rotation: euler(axis_order, axis_values, angle_unit),
                axis_values,
                axis_order,
                dofs: b.dofs,
                limits,
                parent: usize::MAX,
                twin_of: None,
            });
        }
        // Hierarchy: every bone gets exactly one parent.
        let joint_of = |n: &str| -> Option<usize> {
            if n == "root" {
                Some(0)
            } else {
                index.get(n).map(|b| b + 1)
            }
        };
        let mut parent_line = vec![0usize; bones.len()];
        for (line, parent, children) in &hierarchy {
            let p = joint_of(parent).ok_or_else(|| {
                self.err(
                    *line,
                    K::UnknownBone {
                        name: parent.clone(),
                    },
                )
            })?;
            for c in children {
                let ci = *index
                    .get(c)
                    .ok_or_else(|| self.err(*line, K::UnknownBone { name: c.clone() }))?;
                if bones[ci].parent != usize::MAX {
                    return Err(self.err(*line, K::RepeatedInHierarchy { name: c.clone() }));
                }
                bones[ci].parent = p;
                parent_line[ci] = *line;
            }
        }
        if let Some(b) = bones.iter().find(|b| b.parent == usize::MAX) {
            let line = hierarchy.last().map(|h| h.0).unwrap_or(self.last_line);
            return Err(self.err(
                line,
                K::MissingFromHierarchy {
                    name: b.name.clone(),
                },
            ));
        }
        // Cycles: follow parents from each bone until the root or a joint already known to
        // reach it (so each joint is walked once: linear in the bones); meeting a joint of the
        // walk in hand again is a cycle.
        let joints = bones.len() + 1;
        const UNSEEN: u8 = 0;
        const ON_WALK: u8 = 1;
        const REACHES_ROOT: u8 = 2;
        let mut state = vec![UNSEEN; joints];
        state[0] = REACHES_ROOT;
        let mut walk = Vec::new();
        for start in 1..joints {
            walk.clear();
            let mut j = start;
            while state[j] == UNSEEN {
                state[j] = ON_WALK;
                walk.push(j);
                j = bones[j - 1].parent;
            }
            if state[j] == ON_WALK {
                // The cycle is the walk from j's first visit on.
                let from = walk.iter().position(|&k| k == j).unwrap_or(0);
                let cycle = &walk[from..];
                let mut names: Vec<String> = cycle
                    .iter()
                    .take(6)
                    .map(|&k| clip(&bones[k - 1].name).into_owned())
                    .collect();
                if cycle.len() > 6 {
                    names.push(format!("… ({} bones)", cycle.len()));
                }
                names.push(clip(&bones[j - 1].name).into_owned());
                return Err(self.err(
                    parent_line[j - 1],
                    K::Cycle {
                        path: names.join(" → "),
                    },
                ));
            }
            for &k in &walk {
                state[k] = REACHES_ROOT;
            }
        }
        let parents: Vec<Option<usize>> = std::iter::once(None)
            .chain(bones.iter().map(|b| Some(b.parent)))
            .collect();
        // Breadth-first from the root: parents before children, iteratively.
        let mut children = vec![Vec::new(); joints];
        for (j, p) in parents.iter().enumerate() {
            if let Some(p) = p {
                children[*p].push(j);
            }
        }
        let mut eval_order = vec![0];
        let mut k = 0;
        while k < eval_order.len() {
            let j = eval_order[k];
            eval_order.extend(children[j].iter().copied());
            k += 1;
        }
        Ok(Skeleton {
            name,
            file: self.file.to_string(),
            length_multiplier,
            angle_unit,
            root,
            bones,
            parents,
            eval_order,
            roles: Default::default(),
        })
    }
}

/// Whether every coordinate of `v` is within `max` (metres) of 0.
fn within(v: DVec3, max: f64) -> bool {
    v.is_finite() && v.abs().max_element() <= max
}

fn limit_value(t: &str) -> Option<f64> {
    match t.to_ascii_lowercase().as_str() {
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        s => s.parse::<f64>().ok().filter(|v| v.is_finite()),
    }
}

/// An `axis a b c ORDER` rotation: values paired with the order's letters, first applied first.
fn euler(order: [Channel; 3], values: [f64; 3], unit: AngleUnit) -> glam::DQuat {
    compose(
        order
            .iter()
            .zip(values)
            .map(|(c, v)| (*c, unit.to_radians(v))),
    )
}

/// Writes a skeleton as an ASF file that [`parse_asf`] (and other Acclaim readers) read back.
pub fn write_asf(s: &Skeleton) -> String {
    let mut o = String::new();
    let u = 1.0 / s.length_to_metres();
    let unit = s.angle_unit;
    let deg = |v: f64| unit.from_radians(v);
    let order = |a: &[Channel; 3]| {
        a.iter()
            .map(|c| c.name()[1..].to_uppercase())
            .collect::<String>()
    };
    let _ = writeln!(o, ":version 1.10\n:name {}", s.name);
    let _ = writeln!(
        o,
        ":units\n  mass 1.0\n  length {}\n  angle {}",
        s.length_multiplier,
        if unit == AngleUnit::Degrees {
            "deg"
        } else {
            "rad"
        }
    );
    let _ = writeln!(o, ":documentation\n  written by walkreach");
    let chans: Vec<String> = s
        .root
        .order
        .iter()
        .map(|c| c.name().to_uppercase())
        .collect();
    let p = s.root.position * u;
    let ov = s.root.orientation_values;
    let _ = writeln!(
        o,
        ":root\n  order {}\n  axis {}\n  position {} {} {}\n  orientation {} {} {}",
        chans.join(" "),
        order(&s.root.axis_order),
        p.x,
        p.y,
        p.z,
        ov[0],
        ov[1],
        ov[2]
    );
    let _ = writeln!(o, ":bonedata");
    for (i, b) in s.bones.iter().enumerate() {
        let _ = writeln!(
            o,
            "  begin\n    id {}\n    name {}",
            b.id.unwrap_or(i as i64 + 1),
            b.name
        );
        let d = b.direction;
        let _ = writeln!(o, "    direction {} {} {}", d.x, d.y, d.z);
        let _ = writeln!(o, "    length {}", b.length * u);
        let a = b.axis_values;
        let _ = writeln!(
            o,
            "    axis {} {} {} {}",
            a[0],
            a[1],
            a[2],
            order(&b.axis_order)
        );
        if !b.dofs.is_empty() {
            let names: Vec<&str> = b.dofs.iter().map(|c| c.name()).collect();
            let _ = writeln!(o, "    dof {}", names.join(" "));
            for (k, (lo, hi)) in b.limits.iter().enumerate() {
                let fmt = |v: f64| {
                    if v.is_infinite() {
                        if v > 0.0 {
                            "inf".to_string()
                        } else {
                            "-inf".to_string()
                        }
                    } else {
                        // Round away the degree/radian round trip (59.99999999999999 → 60).
                        format!("{}", (deg(v) * 1e9).round() / 1e9)
                    }
                };
                let head = if k == 0 { "    limits" } else { "          " };
                let _ = writeln!(o, "{head} ({} {})", fmt(*lo), fmt(*hi));
            }
        }
        let _ = writeln!(o, "  end");
    }
    let _ = writeln!(o, ":hierarchy\n  begin");
    let names = s.joint_names();
    for j in 0..s.joint_count() {
        let kids: Vec<&str> = (1..s.joint_count())
            .filter(|&c| s.parents[c] == Some(j))
            .map(|c| names[c])
            .collect();
        if !kids.is_empty() {
            let _ = writeln!(o, "    {} {}", names[j], kids.join(" "));
        }
    }
    let _ = writeln!(o, "  end");
    o
}
