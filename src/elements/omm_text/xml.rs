//! CCSDS OMM XML (CCSDS 505.0-B, NDM/XML): read by quick-xml, or, for a
//! document in the plain shape that CelesTrak and Space-Track serve, by a scan
//! of its bytes that takes the same records from it in a fraction of the time.

use std::borrow::Cow;

use super::{CatalogError, Entries, LineCounter, Record, unreadable};
use crate::time::shorten;

/// The entries of an XML document: an `<omm>` root, or an `<ndm>` root
/// holding `<omm>` messages. Inside an `<omm>`, every element holding text is
/// a key (its local name) and the text its value; `COMMENT` and
/// `USER_DEFINED` elements are skipped.
pub(super) fn read_xml(text: &str, entries: &mut Entries) -> Result<(), CatalogError> {
    let before = entries.next_index();
    let mut stop = None;
    let plain = read_plain(text, entries, &mut stop);
    if let Some(stop) = stop {
        return Err(stop);
    }
    if plain.is_some() {
        return Ok(());
    }
    entries.entries.truncate(before);
    read_events(text, entries)
}

/// The deepest an OMM XML document may nest its elements: an `<ndm>`, an
/// `<omm>`, its header, metadata or data, their sections and a value are six
/// deep.
pub const MAX_XML_DEPTH: usize = 32;

/// The offset of the first `<` in `bytes` from `from` (or their length), and
/// whether a `&` or a `\r` comes before it: a reference to resolve, or a line
/// end XML makes a `\n`, where the text is no slice of the document. Eight
/// bytes at a time: the text between two tags is mostly a value or an
/// indentation of a few bytes, where a search costs more in setting up than it
/// saves, and looking for the three bytes in the same words spares a second
/// pass over each value.
fn next_tag(bytes: &[u8], from: usize) -> (usize, bool) {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGHS: u64 = 0x8080_8080_8080_8080;
    // A high bit in every byte of `word` equal to the byte repeated in
    // `pattern`, and possibly in bytes above such a byte, never below the
    // first (Hacker's Delight §6-1: borrows only run upwards).
    let has = |word: u64, pattern: u64| {
        let x = word ^ pattern;
        x.wrapping_sub(ONES) & !x & HIGHS
    };
    let mut at = from;
    let mut marked = false;
    while let Some(chunk) = bytes.get(at..at + 8) {
        let word = u64::from_le_bytes(chunk.try_into().unwrap_or_default());
        let lt = has(word, u64::from(b'<') * ONES);
        let marks = has(word, u64::from(b'&') * ONES) | has(word, u64::from(b'\r') * ONES);
        if lt != 0 {
            // The bits below the first `<`: a mark among them is one (the
            // lowest flagged byte of each search is a match).
            let before = (lt & lt.wrapping_neg()) - 1;
            return (at + lt.trailing_zeros() as usize / 8, marked || marks & before != 0);
        }
        marked |= marks != 0;
        at += 8;
    }
    let rest = &bytes[at.min(bytes.len())..];
    let length = rest.iter().position(|&b| b == b'<').unwrap_or(rest.len());
    (at + length, marked || rest[..length].iter().any(|&b| b == b'&' || b == b'\r'))
}

/// Whether `bytes` starts with `name`, compared eight bytes at a time (the
/// last eight overlapping the ones before): a name is a few words, which a
/// call to `memcmp` at every end tag took longer to set up than to compare.
fn starts_with(bytes: &[u8], name: &[u8]) -> bool {
    let Some(head) = bytes.get(..name.len()) else {
        return false;
    };
    let Some(last) = name.len().checked_sub(8) else {
        return head.iter().zip(name).all(|(a, b)| a == b);
    };
    let word = |text: &[u8], at: usize| u64::from_le_bytes(text[at..at + 8].try_into().unwrap_or_default());
    (0..last).step_by(8).all(|at| word(head, at) == word(name, at)) && word(head, last) == word(name, last)
}

/// Whether each byte is one of a name other than the colon of a namespace
/// prefix: `A-Za-z0-9_.-`.
const NAME_BYTES: [bool; 256] = {
    let mut names = [false; 256];
    let mut byte = 0;
    while byte < 256 {
        let b = byte as u8;
        names[byte] = b.is_ascii_alphanumeric() || b == b'_' || b == b'.' || b == b'-';
        byte += 1;
    }
    names
};

/// A scan of a document's bytes, from `at`.
struct Plain<'a> {
    text: &'a str,
    at: usize,
}

impl<'a> Plain<'a> {
    fn bytes(&self) -> &'a [u8] {
        self.text.as_bytes()
    }

    fn peek(&self) -> Option<u8> {
        self.bytes().get(self.at).copied()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(|b| b.is_ascii_whitespace()) {
            self.at += 1;
        }
    }

    /// An ASCII XML name (`[A-Za-z_:][A-Za-z0-9_.:-]*`) and its local part
    /// (after the last `:`), or `None`.
    // Inlined at both calls, one for every tag: the names then come back in
    // registers rather than through memory, some 20 instructions a tag.
    #[inline(always)]
    fn name(&mut self) -> Option<(&'a str, &'a str)> {
        let start = self.at;
        let bytes = self.bytes();
        if !self.peek().is_some_and(|b| b.is_ascii_alphabetic() || b == b'_' || b == b':') {
            return None;
        }
        // Name bytes up to each colon, the local part starting after the last;
        // eight at a time while they last, with one branch for the eight.
        let mut local = start;
        loop {
            while let Some(chunk) = bytes.get(self.at..self.at + 8)
                && chunk.iter().fold(true, |all, &b| all & NAME_BYTES[usize::from(b)])
            {
                self.at += 8;
            }
            let rest = &bytes[self.at..];
            self.at += rest.iter().position(|&b| !NAME_BYTES[usize::from(b)]).unwrap_or(rest.len());
            if bytes.get(self.at) != Some(&b':') {
                break;
            }
            self.at += 1;
            local = self.at;
        }
        // The ends are at ASCII bytes: char boundaries.
        Some((self.text.get(start..self.at)?, self.text.get(local..self.at)?))
    }

    /// Past `needle`, from here; `None` when the text ends first.
    fn past(&mut self, needle: &str) -> Option<()> {
        let found = self.text.get(self.at..)?.find(needle)?;
        self.at += found + needle.len();
        Some(())
    }
}

/// The entries of a document in the plain shape, or `None` when it is not
/// plain: elements with ASCII names and attributes whose values hold neither
/// `<` nor `&`, text without carriage returns (and with only the predefined
/// references and character references), comments, an XML
/// declaration first, and nothing else (no CDATA, DOCTYPE or other processing
/// instruction). A plain document is well-formed when its end tags match and it
/// has one root, which this checks; anything else, errors included, is left
/// to [`read_events`], which reads what this reads to the same entries.
/// A limit that stops the scan is put in `stop` (and the scan answers
/// `None`).
fn read_plain(text: &str, entries: &mut Entries, stop: &mut Option<CatalogError>) -> Option<()> {
    let mut lines = LineCounter { text: text.as_bytes(), offset: 0, line: 1 };
    // The record of the `<omm>` being read, if `reading`: one for every
    // message, cleared for the next, so that the fields' room is allocated
    // once.
    let mut record = Record::new(None);
    let mut reading = false;
    // The open elements' qualified and local names.
    let mut open: Vec<(&str, &str)> = Vec::new();
    let mut content: Option<usize> = None;
    // Whether a comment split the innermost element's text so far, and
    // whether it holds a `&` or a `\r`.
    let mut split = false;
    let mut marked = false;
    let mut root_seen = false;
    let mut scan = Plain { text, at: 0 };
    if text.starts_with("<?xml") {
        scan.past("?>")?;
    }
    loop {
        // Text up to the next tag; outside the root only white space.
        let (tag, marks) = next_tag(scan.bytes(), scan.at);
        if open.is_empty() {
            if !scan.bytes()[scan.at..tag].trim_ascii().is_empty() {
                return None;
            }
        } else {
            marked |= marks;
        }
        if tag == text.len() {
            break;
        }
        scan.at = tag + 1;
        match scan.peek()? {
            b'!' => {
                if !text.get(scan.at..)?.starts_with("!--") {
                    return None;
                }
                scan.past("-->")?;
                split |= content.is_some();
            }
            b'/' => {
                scan.at += 1;
                let (name, local) = open.pop()?;
                if !starts_with(&scan.bytes()[scan.at..], name.as_bytes()) {
                    return None;
                }
                scan.at += name.len();
                scan.skip_space();
                // A value a comment splits is put together by the events.
                if scan.peek()? != b'>' || split {
                    return None;
                }
                scan.at += 1;
                if local == "omm" && open.len() <= 1 {
                    if !reading {
                        return None;
                    }
                    if let Err(limit) = entries.push_placed(&record, &mut |offset| lines.line_at(offset)) {
                        *stop = Some(limit);
                        return None;
                    }
                    reading = false;
                } else if reading
                    && let Some(content) = content
                    && local != "COMMENT"
                    && local != "USER_DEFINED"
                {
                    let value = text.get(content..tag)?;
                    // Trimmed of XML's white space once the references are
                    // resolved, as the events do; a reference that is not
                    // predefined is an error they name, and a `\r` is a line
                    // end they put together.
                    let value = match marked {
                        true if value.contains('\r') => return None,
                        true => Cow::Owned(quick_xml::escape::unescape(value).ok()?.trim_ascii().to_owned()),
                        false => Cow::Borrowed(value.trim_ascii()),
                    };
                    if !value.is_empty() {
                        record.push(Cow::Borrowed(local), value, Some(tag));
                    }
                }
                content = None;
                marked = false;
            }
            _ => {
                let (name, local) = scan.name()?;
                // Attributes, each after white space: name = "value".
                let empty = loop {
                    let spaced = scan.peek().is_some_and(|b| b.is_ascii_whitespace());
                    scan.skip_space();
                    match scan.peek()? {
                        b'>' => break false,
                        b'/' => {
                            scan.at += 1;
                            if scan.peek()? != b'>' {
                                return None;
                            }
                            break true;
                        }
                        _ if spaced => {
                            scan.name()?;
                            scan.skip_space();
                            if scan.peek()? != b'=' {
                                return None;
                            }
                            scan.at += 1;
                            scan.skip_space();
                            let quote = scan.peek().filter(|b| matches!(b, b'"' | b'\''))?;
                            scan.at += 1;
                            // The value ends at its quote, and holds no `<` or `&`.
                            let value = scan.bytes().get(scan.at..)?;
                            let end = value.iter().position(|&b| b == quote || b == b'<' || b == b'&')?;
                            if value[end] != quote {
                                return None;
                            }
                            scan.at += end + 1;
                        }
                        _ => return None,
                    }
                };
                scan.at += 1;
                if open.is_empty() {
                    // One root, an <ndm> or an <omm>; anything else is an
                    // error the events name.
                    if root_seen || empty || !matches!(local, "ndm" | "omm") {
                        return None;
                    }
                    root_seen = true;
                } else if open.len() == 1 && !reading && local != "omm" {
                    return None;
                }
                if local == "omm" && open.len() <= 1 {
                    record.clear();
                    record.line = Some(tag);
                    reading = true;
                }
                split = false;
                marked = false;
                if empty {
                    content = None;
                } else {
                    // Deeper is an error the events name.
                    if open.len() == MAX_XML_DEPTH {
                        return None;
                    }
                    open.push((name, local));
                    content = Some(scan.at);
                }
            }
        }
    }
    (root_seen && open.is_empty()).then_some(())
}

/// [`read_xml`] by quick-xml's events, for any document: quick-xml checks the document and finds the tags; the values are slices of
/// the text between an element's start and end tags, borrowed and never
/// decoded again, unless the element holds a reference, CDATA or a carriage
/// return, whose text is then put together from the reader's events.
fn read_events(text: &str, entries: &mut Entries) -> Result<(), CatalogError> {
    use quick_xml::events::Event;

    let mut reader = quick_xml::Reader::from_str(text);
    let mut lines = LineCounter { text: text.as_bytes(), offset: 0, line: 1 };
    let mut record: Option<Record<'_>> = None;
    // The open elements' local names; where the innermost one's content
    // starts; and its text put together when it cannot be a slice.
    let mut open: Vec<&str> = Vec::new();
    let mut content = 0;
    let mut assembled: Option<String> = None;
    let mut root_seen = false;
    // The text of the innermost element from its start to `end`, markup and all.
    let so_far = |content: usize, end: usize| text.get(content..end).unwrap_or_default();
    loop {
        entries.tick()?;
        let start = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let line = lines.line_at(reader.error_position() as usize);
            unreadable(Some(line), shorten(&e.to_string()), "well-formed XML")
        })?;
        match event {
            Event::Start(tag) => {
                let name = tag_name(text, start, tag.name().as_ref().len());
                match (open.len(), record.is_some()) {
                    (0, _) if root_seen => {
                        return Err(unreadable(
                            Some(lines.line_at(start)),
                            format!("<{name}> after the root"),
                            "one root element",
                        )
                        .into());
                    }
                    (0, _) | (1, false) if name == "omm" => {
                        record = Some(Record::new(Some(start)));
                    }
                    (0, _) if name == "ndm" => {}
                    (0, _) => {
                        return Err(unreadable(
                            Some(lines.line_at(start)),
                            format!("a <{name}> root"),
                            "an <ndm> root holding <omm> messages, or an <omm> root",
                        )
                        .into());
                    }
                    (1, false) => {
                        return Err(unreadable(
                            Some(lines.line_at(start)),
                            format!("an <{name}> in the <ndm>"),
                            "only <omm> messages (orbit sources are mean elements)",
                        )
                        .into());
                    }
                    _ => {}
                }
                root_seen = true;
                if open.len() == MAX_XML_DEPTH {
                    return Err(unreadable(
                        Some(lines.line_at(start)),
                        format!("<{name}> nested {} elements deep", MAX_XML_DEPTH + 1),
                        format!("at most {MAX_XML_DEPTH} (an OMM nests six)"),
                    )
                    .into());
                }
                open.push(name);
                content = reader.buffer_position() as usize;
                assembled = None;
            }
            // Text is the slice between the tags; a carriage return in it
            // (XML 1.0 §2.11 makes CRLF and CR one LF) needs the decoded text.
            Event::Text(piece) => {
                if let Some(assembled) = assembled.as_mut() {
                    assembled.push_str(&piece.xml10_content());
                } else if piece.as_ref().contains('\r') {
                    assembled = Some(so_far(content, start).to_owned() + &piece.xml10_content());
                }
            }
            Event::CData(piece) => {
                assembled.get_or_insert_with(|| so_far(content, start).to_owned()).push_str(&piece.xml10_content());
            }
            Event::GeneralRef(reference) => {
                let resolved = match reference.resolve_char_ref() {
                    Ok(Some(c)) => Some(Cow::Owned(c.to_string())),
                    Ok(None) => quick_xml::escape::resolve_predefined_entity(&reference).map(Cow::Borrowed),
                    Err(_) => None,
                };
                let Some(resolved) = resolved else {
                    return Err(unreadable(
                        Some(lines.line_at(start)),
                        format!("&{};", shorten(&reference)),
                        "well-formed XML (only the predefined entities and character references)",
                    )
                    .into());
                };
                assembled.get_or_insert_with(|| so_far(content, start).to_owned()).push_str(&resolved);
            }
            Event::End(_) => {
                let name = open.pop().unwrap_or_default();
                if name == "omm"
                    && open.len() <= 1
                    && let Some(done) = record.take()
                {
                    entries.push_placed(&done, &mut |offset| lines.line_at(offset))?;
                } else if let Some(record) = record.as_mut()
                    && content <= start
                    && name != "COMMENT"
                    && name != "USER_DEFINED"
                {
                    // Text is trimmed once whole: trimming each piece would
                    // also cut the spaces next to a reference
                    // (`CELESTIS-02 &amp; TAURUS R/B`).
                    let value = match assembled.take() {
                        Some(found) => Cow::Owned(found.trim_ascii().to_owned()),
                        None => Cow::Borrowed(so_far(content, start).trim_ascii()),
                    };
                    if !value.is_empty() {
                        record.push(Cow::Borrowed(name), value, Some(start));
                    }
                }
                // The text of an element that held others is theirs, not its own.
                content = usize::MAX;
                assembled = None;
            }
            Event::Empty(_) if open.is_empty() => {
                return Err(unreadable(
                    Some(lines.line_at(start)),
                    format!("an empty <{}/> root", tag_name(text, start, text.len())),
                    "an <ndm> root holding <omm> messages, or an <omm> root",
                )
                .into());
            }
            // An element inside makes the text its parent's no more.
            Event::Empty(_) => {
                content = usize::MAX;
                assembled = None;
            }
            // A comment or a processing instruction inside an element's text
            // splits it: the text is then its pieces, without the markup.
            Event::Comment(_) | Event::PI(_) if content <= start && assembled.is_none() => {
                assembled = Some(so_far(content, start).to_owned());
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !root_seen {
        return Err(unreadable(Some(lines.line_at(text.len())), "no root element", "an <ndm> or <omm> root").into());
    }
    if let Some(name) = open.last() {
        return Err(
            unreadable(Some(lines.line_at(text.len())), format!("<{name}> never closed"), "well-formed XML").into()
        );
    }
    Ok(())
}

/// The local name (without a namespace prefix) of the tag that starts at
/// `offset` in `text`, where the reader found it, and whose qualified name is
/// at most `length` bytes long.
fn tag_name(text: &str, offset: usize, length: usize) -> &str {
    let tag = text.as_bytes().get(offset + 1..).unwrap_or_default();
    let tag = &tag[..length.min(tag.len())];
    let end = tag.iter().position(|&b| b.is_ascii_whitespace() || b == b'>' || b == b'/').unwrap_or(tag.len());
    // The name ends at an ASCII byte or at the end of the text: a char boundary.
    let name = text.get(offset + 1..offset + 1 + end).unwrap_or_default();
    name.rsplit_once(':').map_or(name, |(_, local)| local)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entries as the events read them, and whether the scan read the same.
    fn both(text: &str) -> (String, Option<String>) {
        let read = |plain: bool| {
            let mut entries = Entries::new(crate::elements::ReadLimits::unbounded());
            let read = match plain {
                true => read_plain(text, &mut entries, &mut None).ok_or(()),
                false => read_events(text, &mut entries).map_err(|_| ()),
            };
            (read, entries.finish())
        };
        let (events, entries) = read(false);
        let events = format!("{:?}", events.map(|()| entries));
        let (plain, entries) = read(true);
        (events, plain.ok().map(|()| format!("{:?}", Ok::<_, ()>(entries))))
    }

    const RECORD: &str = "<omm id=\"CCSDS_OMM_VERS\" version='2.0'>\n<header><CREATION_DATE/></header>\n<body><segment>\
        <metadata><OBJECT_NAME> ISS (ZARYA) </OBJECT_NAME><OBJECT_ID>1998-067A</OBJECT_ID>\
        <MEAN_ELEMENT_THEORY>SGP4</MEAN_ELEMENT_THEORY></metadata><data><meanElements>\n\
        <EPOCH>2008-09-20T12:25:40.104192</EPOCH><MEAN_MOTION units=\"rev/day\">15.72125391</MEAN_MOTION>\n\
        <ECCENTRICITY>.0006703</ECCENTRICITY><INCLINATION>51.6416</INCLINATION><RA_OF_ASC_NODE>247.4627</RA_OF_ASC_NODE>\
        <ARG_OF_PERICENTER>130.5360</ARG_OF_PERICENTER><MEAN_ANOMALY>325.0288</MEAN_ANOMALY></meanElements>\
        <tleParameters><NORAD_CAT_ID>25544</NORAD_CAT_ID><BSTAR>-.11606E-4</BSTAR>\n</tleParameters>\
        <COMMENT>not a key</COMMENT></data></segment></body></omm>";

    #[test]
    fn the_next_tag_is_found_with_the_marks_before_it() {
        for text in [
            "",
            "<",
            "abc",
            "a&b",
            "12345678<&",
            "1234567&<",
            "&",
            "        &       <",
            "x<y&z<",
            "&&&&&&&&&",
            "\r\n      <a>",
            "1234567\r<",
            "12345678<\r",
            "\x01\x00&\x01\r\x01<\x01\r",
            "\u{e9}\r\u{2028}<",
            "a&'\x0c=<\r",
        ] {
            for from in 0..=text.len() {
                let rest = &text.as_bytes()[from..];
                let length = rest.iter().position(|&b| b == b'<').unwrap_or(rest.len());
                let expected = (from + length, rest[..length].iter().any(|&b| b == b'&' || b == b'\r'));
                assert_eq!(next_tag(text.as_bytes(), from), expected, "{text:?} from {from}");
            }
        }
    }

    #[test]
    fn names_are_compared_whole() {
        let names = ["a", "omm", "data", "EPOCH", "header", "segment", "metadata", "OBJECT_ID", "MEAN_MOTION_DDOT"];
        for name in names {
            for other in names {
                for suffix in ["", ">", "X >", "_DOT>"] {
                    let text = format!("{other}{suffix}");
                    assert_eq!(starts_with(text.as_bytes(), name.as_bytes()), text.starts_with(name), "{name} {text}");
                }
            }
            for at in 0..name.len() {
                let mut changed = name.as_bytes().to_vec();
                changed[at] ^= 0x20;
                assert!(!starts_with(&changed, name.as_bytes()), "{name} at {at}");
            }
        }
    }

    #[test]
    fn plain_documents_are_scanned_to_the_entries_of_the_events() {
        let two = format!("<?xml version=\"1.0\"?>\n<ndm xmlns:xsi=\"x\">\n<!-- two -->\n{RECORD}\n{RECORD}\n</ndm>\n");
        let bad = RECORD.replace("51.6416", "x").replace("-.11606E-4", "");
        let crlf = two.replace('\n', "\r\n");
        let referenced = RECORD.replace("ISS (ZARYA)", "&#32;ISS &amp; &#x5A;ARYA &lt;1&gt; ");
        for document in [
            RECORD.to_owned(),
            two,
            crlf,
            format!("<ndm>{bad}{RECORD}</ndm>"),
            format!("<ndm>{RECORD}</ndm >"),
            referenced,
            RECORD.replace("rev/day", "rev>day").replace("'2.0'", "'2\"0'"),
        ] {
            let (events, plain) = both(&document);
            assert!(events.starts_with("Ok(["), "{events}");
            assert_eq!(Some(&events), plain.as_ref(), "{document}");
        }
    }

    #[test]
    fn what_is_not_plain_is_left_to_the_events() {
        for document in [
            RECORD.replace("ISS (ZARYA)", "ISS &nbsp; ZARYA"),
            RECORD.replace("ISS (ZARYA)", "<![CDATA[ISS]]>"),
            RECORD.replace("ISS (ZARYA)", "ISS<!-- c --> (ZARYA)"),
            RECORD.replace("1998-067A", "1998\r\n-067A"),
            RECORD.replace("1998-067A", "1998-067A\r"),
            RECORD.replace("rev/day", "rev&amp;day"),
            RECORD.replace("rev/day", "rev<day"),
            RECORD.replace("</OBJECT_ID>", "</OBJECT>"),
            RECORD.replace("<omm ", "<opm "),
            format!("{RECORD}{RECORD}"),
            format!("<!DOCTYPE omm>{RECORD}"),
            format!("x{RECORD}"),
            RECORD[..RECORD.len() - 6].to_owned(),
            RECORD.replace("version='2.0'", "version=2.0"),
            RECORD.replace("OBJECT_NAME", "NOM_DE_L_OBJET_É"),
        ] {
            let mut entries = Entries::new(crate::elements::ReadLimits::unbounded());
            assert!(read_plain(&document, &mut entries, &mut None).is_none(), "{document}");
        }
    }
}
