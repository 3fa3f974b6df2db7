//! The BVH reader: text → [`Bvh`], or a [`ParseError`] naming the file, the line and what was
//! expected.
//!
//! The HIERARCHY is read as a stream of tokens, so braces may sit on their own line or beside a
//! name (`JOINT Neck {`), and keywords and channel names are case-insensitive. It is read with
//! an explicit stack, not recursion, so no nesting depth can overflow the stack. The MOTION
//! table is read line by line: one frame per non-blank line, which must hold exactly the
//! hierarchy's channel total. Lines may end in LF, CRLF or a lone CR, mixed.
//!
//! Decisions where files disagree with the format: a `Frames:` count that differs from the
//! frame lines present is an error (a cut-off or concatenated file), as is a file with no
//! frame; frames are numbered from 1 in messages.

use super::{channel_name, Bvh, BvhJoint};
use crate::error::{number, ParseError, ParseErrorKind as K};
use crate::limits::{
    name_too_long, pose_cells_exceeded, MAX_BONES, MAX_BVH_COORDINATE, MAX_FRAMES,
};
use crate::skeleton::Channel;
use glam::DVec3;
use std::collections::HashSet;

/// The smallest frame time accepted (10 000 fps, the AMC reader's limit too).
const MIN_FRAME_TIME: f64 = 1e-4;

/// Parses a BVH file's text. `file` is the name used in error messages.
pub fn parse_bvh(file: &str, text: &str) -> Result<Bvh, ParseError> {
    crate::limits::check_file_size(file, text)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines = split_lines(text);
    let mut p = Parser {
        file,
        last_line: lines.len().max(1),
        cursor: Cursor {
            lines: &lines,
            next: 0,
            line: 1,
            tokens: Vec::new(),
            at: 0,
        },
    };
    let joints = p.hierarchy()?;
    let (frames, frame_time, values, frame_lines) = p.motion(&joints)?;
    Ok(Bvh {
        file: file.to_string(),
        joints,
        frames,
        frame_time,
        values,
        frame_lines,
    })
}

/// Lines with their 1-based numbers; `\r\n`, `\n` and a lone `\r` each end a line.
fn split_lines(text: &str) -> Vec<(usize, &str)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => {
                out.push((out.len() + 1, &text[start..i]));
                start = i + 1;
            }
            b'\r' => {
                out.push((out.len() + 1, &text[start..i]));
                if bytes.get(i + 1) == Some(&b'\n') {
                    i += 1;
                }
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    if start < text.len() {
        out.push((out.len() + 1, &text[start..]));
    }
    out
}

/// Whitespace-separated tokens with `{` and `}` split off as tokens of their own.
fn split_tokens<'a>(line: &'a str, out: &mut Vec<&'a str>) {
    for word in line.split_whitespace() {
        let mut start = 0;
        for (i, c) in word.char_indices() {
            if c == '{' || c == '}' {
                if start < i {
                    out.push(&word[start..i]);
                }
                out.push(&word[i..i + 1]);
                start = i + 1;
            }
        }
        if start < word.len() {
            out.push(&word[start..]);
        }
    }
}

fn is_brace(t: &str) -> bool {
    t == "{" || t == "}"
}

/// A BVH channel name, case-insensitive.
fn parse_channel(t: &str) -> Option<Channel> {
    Some(match t.to_ascii_lowercase().as_str() {
        "xposition" => Channel::Tx,
        "yposition" => Channel::Ty,
        "zposition" => Channel::Tz,
        "xrotation" => Channel::Rx,
        "yrotation" => Channel::Ry,
        "zrotation" => Channel::Rz,
        _ => return None,
    })
}

#[derive(Clone, Copy)]
struct Tok<'a> {
    line: usize,
    text: &'a str,
}

/// Tokens of the hierarchy, loaded one line at a time (the MOTION table is never tokenised).
struct Cursor<'a> {
    lines: &'a [(usize, &'a str)],
    /// Index of the next line to load.
    next: usize,
    /// Number of the line whose tokens are loaded.
    line: usize,
    tokens: Vec<&'a str>,
    at: usize,
}

impl<'a> Cursor<'a> {
    fn next(&mut self) -> Option<Tok<'a>> {
        while self.at >= self.tokens.len() {
            let &(number, text) = self.lines.get(self.next)?;
            self.next += 1;
            self.line = number;
            self.tokens.clear();
            split_tokens(text, &mut self.tokens);
            self.at = 0;
        }
        let text = self.tokens[self.at];
        self.at += 1;
        Some(Tok {
            line: self.line,
            text,
        })
    }

    /// The rest of the loaded line up to a brace, joined by single spaces (a joint's name).
    fn name_on_line(&mut self) -> String {
        let start = self.at;
        while self.at < self.tokens.len() && !is_brace(self.tokens[self.at]) {
            self.at += 1;
        }
        self.tokens[start..self.at].join(" ")
    }

    fn line_has_more(&self) -> bool {
        self.at < self.tokens.len()
    }
}

struct Parser<'a> {
    file: &'a str,
    last_line: usize,
    cursor: Cursor<'a>,
}

/// A joint while its braces are open.
struct Raw {
    joint: BvhJoint,
    has_offset: bool,
    has_channels: bool,
}

const END: &str = "the end of the file";

impl<'a> Parser<'a> {
    fn err(&self, line: usize, kind: K) -> ParseError {
        ParseError::new(self.file, line, kind)
    }

    fn expected(&self, line: usize, expected: &str, found: &str) -> ParseError {
        ParseError::expected(self.file, line, expected, found)
    }

    /// The next token, or an "expected …, found the end of the file" error.
    /// A position or offset value past [`MAX_BVH_COORDINATE`].
    fn coordinate_too_large(&self, line: usize, what: &str, v: f64) -> ParseError {
        self.err(
            line,
            K::TooLarge {
                what: what.into(),
                found: format!("{v:.3e}"),
                limit: format!("{MAX_BVH_COORDINATE:.0e} in the file's unit"),
            },
        )
    }

    fn next_or(&mut self, expected: &str) -> Result<Tok<'a>, ParseError> {
        self.cursor
            .next()
            .ok_or_else(|| self.expected(self.last_line, expected, END))
    }

    fn open_brace(&mut self, what: &str) -> Result<(), ParseError> {
        let t = self.next_or(&format!("'{{' opening {what}"))?;
        if t.text != "{" {
            return Err(self.expected(t.line, &format!("'{{' opening {what}"), t.text));
        }
        Ok(())
    }

    /// A joint's name after ROOT or JOINT, on the keyword's line.
    fn joint_name(&mut self, keyword: Tok) -> Result<String, ParseError> {
        let name = self.cursor.name_on_line();
        if name.is_empty() {
            return Err(self.expected(
                keyword.line,
                &format!("a joint name after {}", keyword.text),
                "nothing",
            ));
        }
        if let Some((found, limit)) = name_too_long(&name) {
            return Err(self.err(
                keyword.line,
                K::TooLarge {
                    what: "the joint's name".into(),
                    found,
                    limit,
                },
            ));
        }
        Ok(name)
    }

    fn hierarchy(&mut self) -> Result<Vec<BvhJoint>, ParseError> {
        let first = self.cursor.next().ok_or_else(|| self.err(1, K::Empty))?;
        if !first.text.eq_ignore_ascii_case("HIERARCHY") {
            return Err(self.expected(first.line, "'HIERARCHY'", first.text));
        }
        let root_kw = self.next_or("'ROOT'")?;
        if !root_kw.text.eq_ignore_ascii_case("ROOT") {
            return Err(self.expected(root_kw.line, "'ROOT'", root_kw.text));
        }
        let name = self.joint_name(root_kw)?;
        self.open_brace(&format!("'{name}'"))?;

        let mut names: HashSet<String> = HashSet::new();
        names.insert(name.clone());
        let mut done: Vec<Option<BvhJoint>> = vec![None];
        let mut stack = vec![Raw {
            joint: new_joint(name, None, false, root_kw.line),
            has_offset: false,
            has_channels: false,
        }];
        // Indices into `done` of the joints on the stack, parallel to `stack`.
        let mut slots = vec![0usize];
        const BODY: &str = "'JOINT', 'End Site', 'OFFSET', 'CHANNELS' or '}'";

        while let Some(top) = stack.last() {
            let in_end_site = top.joint.end_site;
            let t = match self.cursor.next() {
                Some(t) => t,
                None => {
                    return Err(self.err(
                        self.last_line,
                        K::UnclosedBrace {
                            joint: top.joint.name.clone(),
                            opened: top.joint.line,
                        },
                    ))
                }
            };
            let kw = t.text.to_ascii_lowercase();
            match kw.as_str() {
                "}" => {
                    let Some(raw) = stack.pop() else { break };
                    let slot = slots.pop().unwrap_or(0);
                    if !raw.has_offset {
                        return Err(self.expected(
                            t.line,
                            &format!("an OFFSET in '{}'", raw.joint.name),
                            "'}'",
                        ));
                    }
                    done[slot] = Some(raw.joint);
                }
                "offset" => {
                    let name = stack
                        .last()
                        .map(|r| r.joint.name.clone())
                        .unwrap_or_default();
                    if stack.last().is_some_and(|r| r.has_offset) {
                        return Err(self.expected(
                            t.line,
                            &format!("one OFFSET in '{name}'"),
                            "a second OFFSET",
                        ));
                    }
                    let what = format!("the OFFSET of '{name}'");
                    let mut v = [0.0; 3];
                    for x in &mut v {
                        let n = self.next_or(&format!("3 numbers after OFFSET in '{name}'"))?;
                        *x = number(self.file, n.line, &what, n.text)?;
                        if x.abs() > MAX_BVH_COORDINATE {
                            return Err(self.coordinate_too_large(n.line, &what, *x));
                        }
                    }
                    if let Some(r) = stack.last_mut() {
                        r.joint.offset = DVec3::from_array(v);
                        r.has_offset = true;
                    }
                }
                "channels" => {
                    let name = stack
                        .last()
                        .map(|r| r.joint.name.clone())
                        .unwrap_or_default();
                    if in_end_site {
                        return Err(self.expected(
                            t.line,
                            "'OFFSET' or '}' in an End Site",
                            t.text,
                        ));
                    }
                    if stack.last().is_some_and(|r| r.has_channels) {
                        return Err(self.expected(
                            t.line,
                            &format!("one CHANNELS line in '{name}'"),
                            "a second CHANNELS",
                        ));
                    }
                    let n = self.next_or("a channel count after CHANNELS")?;
                    let count = match n.text.parse::<usize>() {
                        Ok(c) if c <= 6 => c,
                        _ => {
                            return Err(self.expected(
                                n.line,
                                "a channel count from 0 to 6 after CHANNELS",
                                n.text,
                            ))
                        }
                    };
                    let mut channels = Vec::with_capacity(count);
                    for _ in 0..count {
                        let c = self.next_or(&format!("{count} channel names after CHANNELS"))?;
                        let ch = parse_channel(c.text).ok_or_else(|| {
                            self.err(
                                c.line,
                                K::UnknownChannel {
                                    name: c.text.to_string(),
                                },
                            )
                        })?;
                        if channels.contains(&ch) {
                            return Err(self.expected(
                                c.line,
                                &format!("each channel once in '{name}'"),
                                c.text,
                            ));
                        }
                        channels.push(ch);
                    }
                    if let Some(r) = stack.last_mut() {
                        r.joint.channels = channels;
                        r.has_channels = true;
                    }
                }
                "joint" | "end" => {
                    if in_end_site {
                        return Err(self.expected(
                            t.line,
                            "'OFFSET' or '}' in an End Site",
                            t.text,
                        ));
                    }
                    let end_site = kw == "end";
                    let name = if end_site {
                        let site = self.next_or("'Site' after 'End'")?;
                        if !site.text.eq_ignore_ascii_case("site") {
                            return Err(self.expected(site.line, "'Site' after 'End'", site.text));
                        }
                        // Provisional, for messages; made unique once every name is known.
                        let parent = stack.last().map_or("", |r| r.joint.name.as_str());
                        format!("{parent}_end")
                    } else {
                        let name = self.joint_name(t)?;
                        if !names.insert(name.clone()) {
                            return Err(self.err(t.line, K::DuplicateJoint { name }));
                        }
                        name
                    };
                    let what = if end_site {
                        "the End Site".to_string()
                    } else {
                        format!("'{name}'")
                    };
                    self.open_brace(&what)?;
                    let parent = slots.last().copied();
                    if done.len() > MAX_BONES {
                        return Err(self.err(
                            t.line,
                            K::TooLarge {
                                what: "the skeleton".into(),
                                found: format!("more than {} joints and end sites", MAX_BONES + 1),
                                limit: format!("{} (the root and {MAX_BONES} more)", MAX_BONES + 1),
                            },
                        ));
                    }
                    done.push(None);
                    slots.push(done.len() - 1);
                    stack.push(Raw {
                        joint: new_joint(name, parent, end_site, t.line),
                        has_offset: false,
                        has_channels: false,
                    });
                }
                "motion" => {
                    let top = stack.last().map(|r| &r.joint);
                    return Err(self.err(
                        t.line,
                        K::UnclosedBrace {
                            joint: top.map(|j| j.name.clone()).unwrap_or_default(),
                            opened: top.map_or(1, |j| j.line),
                        },
                    ));
                }
                _ => return Err(self.expected(t.line, BODY, t.text)),
            }
        }

        let mut joints: Vec<BvhJoint> = done.into_iter().flatten().collect();
        // End Sites: `<parent>_end`, unique among all names.
        for k in 0..joints.len() {
            if joints[k].end_site {
                let parent = joints[k].parent.map_or("root", |p| joints[p].name.as_str());
                let base = format!("{parent}_end");
                let mut name = base.clone();
                let mut n = 2;
                while names.contains(&name) {
                    name = format!("{base}{n}");
                    n += 1;
                }
                names.insert(name.clone());
                joints[k].name = name;
            }
        }
        let mut at = 0;
        for j in &mut joints {
            j.first_channel = at;
            at += j.channels.len();
        }

        match self.cursor.next() {
            None => Err(self.err(
                self.last_line,
                K::MissingSection {
                    name: "MOTION".into(),
                },
            )),
            Some(t) if t.text.eq_ignore_ascii_case("MOTION") => {
                if self.cursor.line_has_more() {
                    let extra = self.cursor.next().map_or("", |t| t.text);
                    return Err(self.expected(t.line, "a new line after MOTION", extra));
                }
                Ok(joints)
            }
            Some(t) if t.text.eq_ignore_ascii_case("ROOT") => Err(self.expected(
                t.line,
                "'MOTION' (walkreach reads one ROOT per file)",
                t.text,
            )),
            Some(t) => Err(self.expected(t.line, "'MOTION'", t.text)),
        }
    }

    /// The MOTION section after the MOTION line: (frames, frame time, values).
    #[allow(clippy::type_complexity)]
    fn motion(
        &mut self,
        joints: &[BvhJoint],
    ) -> Result<(usize, f64, Vec<f64>, Vec<usize>), ParseError> {
        let rest = &self.cursor.lines[self.cursor.next.min(self.cursor.lines.len())..];
        let mut lines = rest.iter().filter(|(_, s)| !s.trim().is_empty());
        let mut frames: Option<usize> = None;
        let mut frame_time: Option<f64> = None;
        while frames.is_none() || frame_time.is_none() {
            let expected = if frames.is_none() {
                "a 'Frames:' line"
            } else {
                "a 'Frame Time:' line"
            };
            let Some(&(n, s)) = lines.next() else {
                return Err(self.expected(self.last_line, expected, END));
            };
            let low = s.split_whitespace().collect::<Vec<_>>().join(" ");
            let low = low.to_ascii_lowercase();
            if let Some(v) = after_keyword(&low, "frames") {
                if frames.is_some() {
                    return Err(self.expected(n, "one 'Frames:' line", "a second one"));
                }
                let count = v
                    .parse::<usize>()
                    .map_err(|_| self.expected(n, "a whole number of frames after 'Frames:'", v))?;
                if count > MAX_FRAMES {
                    return Err(self.err(
                        n,
                        K::TooManyFrames {
                            found: count,
                            max: MAX_FRAMES,
                        },
                    ));
                }
                if count == 0 {
                    return Err(self.expected(n, "at least one frame", "Frames: 0"));
                }
                if let Some((found, limit)) = pose_cells_exceeded(count, joints.len()) {
                    return Err(self.err(
                        n,
                        K::TooLarge {
                            what: "the clip".into(),
                            found,
                            limit,
                        },
                    ));
                }
                frames = Some(count);
            } else if let Some(v) = after_keyword(&low, "frame time") {
                if frame_time.is_some() {
                    return Err(self.expected(n, "one 'Frame Time:' line", "a second one"));
                }
                let t = number(self.file, n, "the frame time", v)?;
                if !(MIN_FRAME_TIME..=1.0 / crate::limits::MIN_FPS).contains(&t) {
                    return Err(self.err(
                        n,
                        K::BadFrameTime {
                            found: v.to_string(),
                        },
                    ));
                }
                frame_time = Some(t);
            } else {
                let found = s.split_whitespace().next().unwrap_or("");
                return Err(self.expected(n, expected, found));
            }
        }
        let (declared, frame_time) = (frames.unwrap_or(0), frame_time.unwrap_or(1.0));

        // Which joint and channel each value slot is, for messages.
        let slots: Vec<(&str, Channel)> = joints
            .iter()
            .flat_map(|j| j.channels.iter().map(move |c| (j.name.as_str(), *c)))
            .collect();
        let channels = slots.len();
        let mut values = Vec::with_capacity(declared.saturating_mul(channels).min(1 << 24));
        let mut found = 0usize;
        let mut first_extra = None;
        let mut frame_lines = Vec::with_capacity(declared.min(MAX_FRAMES));
        for &(n, s) in lines {
            found += 1;
            frame_lines.push(n);
            if found > MAX_FRAMES {
                return Err(self.err(
                    n,
                    K::TooManyFrames {
                        found,
                        max: MAX_FRAMES,
                    },
                ));
            }
            if found > declared {
                first_extra.get_or_insert(n);
                if let Some((what, limit)) = pose_cells_exceeded(found, joints.len()) {
                    return Err(self.err(
                        n,
                        K::TooLarge {
                            what: "the clip".into(),
                            found: format!("at least {what}"),
                            limit,
                        },
                    ));
                }
            }
            let mut given = 0usize;
            for (k, tok) in s.split_whitespace().enumerate() {
                given += 1;
                let Some(&(joint, ch)) = slots.get(k) else {
                    continue;
                };
                match tok.parse::<f64>() {
                    Ok(v)
                        if v.is_finite() && (ch.is_rotation() || v.abs() <= MAX_BVH_COORDINATE) =>
                    {
                        values.push(v)
                    }
                    Ok(v) if v.is_finite() => {
                        let what = format!("{joint} {} in frame {found}", channel_name(ch));
                        return Err(self.coordinate_too_large(n, &what, v));
                    }
                    // The slow path only builds the message.
                    _ => {
                        let what = format!("{joint} {} in frame {found}", channel_name(ch));
                        values.push(number(self.file, n, &what, tok)?);
                    }
                }
            }
            if given != channels {
                return Err(self.err(
                    n,
                    K::FrameValueCount {
                        frame: found,
                        found: given,
                        expected: channels,
                    },
                ));
            }
        }
        if found != declared {
            return Err(self.err(
                first_extra.unwrap_or(self.last_line),
                K::FrameCountMismatch { declared, found },
            ));
        }
        Ok((declared, frame_time, values, frame_lines))
    }
}

fn new_joint(name: String, parent: Option<usize>, end_site: bool, line: usize) -> BvhJoint {
    BvhJoint {
        name,
        parent,
        offset: DVec3::ZERO,
        channels: Vec::new(),
        first_channel: 0,
        end_site,
        line,
    }
}

/// `frames: 12` → `12` (the line already lower-cased with single spaces); also `frames:12`.
fn after_keyword<'s>(line: &'s str, keyword: &str) -> Option<&'s str> {
    let rest = line.strip_prefix(keyword)?.trim_start();
    Some(rest.strip_prefix(':')?.trim())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bvh_lines_end_in_lf_crlf_or_a_lone_cr() {
        let l = split_lines("a\r\nb\nc\rd\n\ne\n");
        let got: Vec<(usize, &str)> = l.into_iter().collect();
        assert_eq!(
            got,
            [(1, "a"), (2, "b"), (3, "c"), (4, "d"), (5, ""), (6, "e")]
        );
        assert_eq!(split_lines("x").len(), 1);
        assert!(split_lines("").is_empty());
    }

    #[test]
    fn bvh_braces_split_off_names() {
        let mut t = Vec::new();
        split_tokens("JOINT Neck{ OFFSET 0 1 0}}", &mut t);
        assert_eq!(t, ["JOINT", "Neck", "{", "OFFSET", "0", "1", "0", "}", "}"]);
    }

    #[test]
    fn bvh_motion_keywords_take_any_spacing() {
        assert_eq!(after_keyword("frames: 12", "frames"), Some("12"));
        assert_eq!(after_keyword("frames:12", "frames"), Some("12"));
        assert_eq!(after_keyword("frame time : 0.1", "frame time"), Some("0.1"));
        assert_eq!(after_keyword("frame time: 0.1", "frames"), None);
        assert_eq!(after_keyword("frames 12", "frames"), None);
    }
}
