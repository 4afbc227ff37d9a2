//! Reading a VTU file without trusting it: a small XML scanner for what VTK files are made of
//! (elements, attributes, text, comments, the `<?xml?>` declaration) and a decoder for inline
//! `ascii` and uncompressed `binary` (base64) data arrays, the formats [`super::Grid::write`]
//! and VTK write. vtkio's reader panics on malformed arrays and sizes its buffers from the
//! file's header, so the readers do not use it. Every error is one line; text taken from the
//! file is quoted with `{:?}` so that a newline in it cannot break the line.

/// Deeper than any VTU file (VTKFile, UnstructuredGrid, Piece, CellData, DataArray): a bound on
/// the scanner's stack that a file of nested tags cannot exhaust.
const MAX_DEPTH: usize = 16;

/// An XML element: name, attributes (values unescaped), text, children.
#[derive(Debug, Default)]
pub(super) struct Element<'a> {
    pub name: &'a str,
    pub attributes: Vec<(&'a str, String)>,
    pub text: String,
    pub children: Vec<Element<'a>>,
}

impl<'a> Element<'a> {
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_str())
    }

    pub fn children_named<'s>(
        &'s self,
        name: &'s str,
    ) -> impl Iterator<Item = &'s Element<'a>> + 's {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The one child `name`; an error if there is none or more than one.
    pub fn only_child<'s>(&'s self, name: &'s str) -> Result<&'s Element<'a>, String> {
        let mut found = self.children_named(name);
        match (found.next(), found.next()) {
            (Some(c), None) => Ok(c),
            (None, _) => Err(format!("<{}> has no <{name}>", self.name)),
            (Some(_), Some(_)) => Err(format!(
                "<{}> has {} <{name}> elements, expected one",
                self.name,
                self.children_named(name).count()
            )),
        }
    }
}

/// The root element of XML text.
pub(super) fn xml(text: &str) -> Result<Element<'_>, String> {
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut rest = text;
    let offset = |rest: &str| text.len() - rest.len();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("<?") {
            let end = r
                .find("?>")
                .ok_or_else(|| format!("byte {}: unterminated <?", offset(rest)))?;
            rest = &r[end + 2..];
        } else if let Some(r) = rest.strip_prefix("<!--") {
            let end = r
                .find("-->")
                .ok_or_else(|| format!("byte {}: unterminated comment", offset(rest)))?;
            rest = &r[end + 3..];
        } else if rest.starts_with("<!") {
            return Err(format!(
                "byte {}: expected an element, found a DTD or CDATA section",
                offset(rest)
            ));
        } else if let Some(r) = rest.strip_prefix("</") {
            let end = r
                .find('>')
                .ok_or_else(|| format!("byte {}: unterminated closing tag", offset(rest)))?;
            let name = r[..end].trim();
            let Some(element) = stack.pop() else {
                return Err(format!(
                    "byte {}: closing tag </{name:?}> without an open element",
                    offset(rest)
                ));
            };
            if element.name != name {
                return Err(format!(
                    "byte {}: expected </{}>, found </{name:?}>",
                    offset(rest),
                    element.name
                ));
            }
            rest = &r[end + 1..];
            close(element, &mut stack, &mut root, offset(rest))?;
        } else if let Some(r) = rest.strip_prefix('<') {
            let at = offset(rest);
            let (element, self_closing, r) = open_tag(r).map_err(|e| format!("byte {at}: {e}"))?;
            rest = r;
            if self_closing {
                close(element, &mut stack, &mut root, at)?;
            } else {
                if stack.len() >= MAX_DEPTH {
                    return Err(format!(
                        "byte {at}: elements nested deeper than {MAX_DEPTH}"
                    ));
                }
                stack.push(element);
            }
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            let chunk = &rest[..end];
            match stack.last_mut() {
                Some(parent) => parent.text.push_str(chunk),
                None if chunk.trim().is_empty() => {}
                None => {
                    return Err(format!(
                        "byte {}: text outside the root element",
                        offset(rest)
                    ))
                }
            }
            rest = &rest[end..];
        }
    }
    if let Some(open) = stack.last() {
        return Err(format!("end of file inside <{}>", open.name));
    }
    root.ok_or_else(|| "no XML element".to_string())
}

/// Attach a finished element to its parent, or make it the root.
fn close<'a>(
    element: Element<'a>,
    stack: &mut [Element<'a>],
    root: &mut Option<Element<'a>>,
    at: usize,
) -> Result<(), String> {
    match stack.last_mut() {
        Some(parent) => parent.children.push(element),
        None if root.is_none() => *root = Some(element),
        None => return Err(format!("byte {at}: a second root element")),
    }
    Ok(())
}

/// The tag after `<`: the element, whether it closes itself, and the text after `>`.
fn open_tag(text: &str) -> Result<(Element<'_>, bool, &str), String> {
    let is_delimiter = |c: char| c.is_ascii_whitespace() || c == '/' || c == '>';
    let end = text.find(is_delimiter).unwrap_or(text.len());
    let name = &text[..end];
    if name.is_empty() || name.contains(['<', '=', '"', '\'']) {
        return Err(format!("expected an element name, found {name:?}"));
    }
    let mut element = Element {
        name,
        ..Element::default()
    };
    let mut rest = &text[end..];
    loop {
        rest = rest.trim_start_matches(|c: char| c.is_ascii_whitespace());
        if let Some(r) = rest.strip_prefix("/>") {
            return Ok((element, true, r));
        }
        if let Some(r) = rest.strip_prefix('>') {
            return Ok((element, false, r));
        }
        let eq = rest
            .find(['=', '>', '<'])
            .filter(|&i| rest.as_bytes()[i] == b'=')
            .ok_or_else(|| format!("<{name}>: expected attribute=\"value\""))?;
        let attribute = rest[..eq].trim();
        if attribute.is_empty() || attribute.contains(is_delimiter) {
            return Err(format!(
                "<{name}>: expected an attribute name, found {attribute:?}"
            ));
        }
        let r = rest[eq + 1..].trim_start_matches(|c: char| c.is_ascii_whitespace());
        let quote = r
            .chars()
            .next()
            .filter(|&c| c == '"' || c == '\'')
            .ok_or_else(|| format!("<{name}>: attribute {attribute}: expected a quoted value"))?;
        let r = &r[1..];
        let close = r
            .find(quote)
            .ok_or_else(|| format!("<{name}>: attribute {attribute}: unterminated value"))?;
        element.attributes.push((attribute, unescape(&r[..close])));
        rest = &r[close + 1..];
    }
}

/// The five predefined entities; anything else is left as written.
fn unescape(value: &str) -> String {
    if !value.contains('&') {
        return value.to_string();
    }
    value
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The scalar types of VTK data arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn named(name: &str) -> Option<Scalar> {
        Some(match name {
            "Int8" => Scalar::I8,
            "UInt8" => Scalar::U8,
            "Int16" => Scalar::I16,
            "UInt16" => Scalar::U16,
            "Int32" => Scalar::I32,
            "UInt32" => Scalar::U32,
            "Int64" => Scalar::I64,
            "UInt64" => Scalar::U64,
            "Float32" => Scalar::F32,
            "Float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// The VTK name of the type.
    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "Int8",
            Scalar::U8 => "UInt8",
            Scalar::I16 => "Int16",
            Scalar::U16 => "UInt16",
            Scalar::I32 => "Int32",
            Scalar::U32 => "UInt32",
            Scalar::I64 => "Int64",
            Scalar::U64 => "UInt64",
            Scalar::F32 => "Float32",
            Scalar::F64 => "Float64",
        }
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    pub fn is_real(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// One value from `bytes` (exactly `size()` of them).
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        let mut w = [0u8; 8];
        let n = self.size();
        w[..n].copy_from_slice(&b[..n]);
        if big_endian {
            w[..n].reverse();
        }
        match self {
            Scalar::I8 => i8::from_le_bytes([w[0]]) as f64,
            Scalar::U8 => w[0] as f64,
            Scalar::I16 => i16::from_le_bytes([w[0], w[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([w[0], w[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::I64 => i64::from_le_bytes(w) as f64,
            Scalar::U64 => u64::from_le_bytes(w) as f64,
            Scalar::F64 => f64::from_le_bytes(w),
        }
    }

    /// The range of an integer type, to check ASCII values against.
    fn range(self) -> Option<(i128, i128)> {
        Some(match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::I64 => (i64::MIN.into(), i64::MAX.into()),
            Scalar::U64 => (0, u64::MAX.into()),
            Scalar::F32 | Scalar::F64 => return None,
        })
    }
}

/// How binary arrays are laid out: the file's byte order and the size of the byte-count header.
#[derive(Debug, Clone, Copy)]
pub(super) struct Encoding {
    pub big_endian: bool,
    pub header: Scalar,
}

impl Encoding {
    /// From the `<VTKFile>` attributes (VTK's defaults: little endian, UInt32 headers).
    pub fn of(root: &Element) -> Result<Encoding, String> {
        let big_endian = match root.attribute("byte_order") {
            None | Some("LittleEndian") => false,
            Some("BigEndian") => true,
            Some(other) => {
                return Err(format!(
                    "byte_order {other:?}, expected LittleEndian or BigEndian"
                ))
            }
        };
        let header = match root.attribute("header_type") {
            None | Some("UInt32") => Scalar::U32,
            Some("UInt64") => Scalar::U64,
            Some(other) => return Err(format!("header_type {other:?}, expected UInt32 or UInt64")),
        };
        if root.attribute("compressor").is_some_and(|c| !c.is_empty()) {
            return Err("compressed data arrays are not supported".into());
        }
        Ok(Encoding { big_endian, header })
    }
}

/// A decoded data array.
#[derive(Debug)]
pub(super) struct Array {
    pub name: String,
    pub scalar: Scalar,
    pub components: usize,
    pub values: Vec<f64>,
}

/// Decode a `<DataArray>`. The values are as many as its text holds, never sized from a count
/// in the file.
pub(super) fn data_array(element: &Element, encoding: Encoding) -> Result<Array, String> {
    let name = element.attribute("Name").unwrap_or("").to_string();
    let what = || format!("DataArray {name:?}");
    let type_name = element.attribute("type").unwrap_or("");
    let scalar = Scalar::named(type_name).ok_or_else(|| {
        format!(
            "{}: type {type_name:?}, expected Int8 ... UInt64, Float32 or Float64",
            what()
        )
    })?;
    let components = match element.attribute("NumberOfComponents") {
        None => 1,
        Some(c) => c
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&c| c >= 1)
            .ok_or_else(|| {
                format!(
                    "{}: NumberOfComponents {c:?}, expected a positive integer",
                    what()
                )
            })?,
    };
    let values = match element.attribute("format").unwrap_or("ascii") {
        "ascii" => ascii(&element.text, scalar).map_err(|e| format!("{}: {e}", what()))?,
        "binary" => {
            binary(&element.text, scalar, encoding).map_err(|e| format!("{}: {e}", what()))?
        }
        other => {
            return Err(format!(
                "{}: format {other:?}, expected ascii or binary (appended data is not supported)",
                what()
            ))
        }
    };
    Ok(Array {
        name,
        scalar,
        components,
        values,
    })
}

fn ascii(text: &str, scalar: Scalar) -> Result<Vec<f64>, String> {
    text.split_ascii_whitespace()
        .map(|word| {
            let bad = || format!("expected a {} value, found {word:?}", scalar.name());
            match scalar.range() {
                None => word.parse::<f64>().map_err(|_| bad()),
                Some((lo, hi)) => {
                    let v = word.parse::<i128>().map_err(|_| bad())?;
                    if v < lo || v > hi {
                        return Err(bad());
                    }
                    Ok(v as f64)
                }
            }
        })
        .collect()
}

fn binary(text: &str, scalar: Scalar, encoding: Encoding) -> Result<Vec<f64>, String> {
    let bytes = base64(text)?;
    let h = encoding.header.size();
    let Some((header, data)) = bytes.split_at_checked(h) else {
        return Err(format!(
            "{} bytes of binary data, shorter than its {h}-byte header",
            bytes.len()
        ));
    };
    let declared = encoding.header.decode(header, encoding.big_endian);
    if declared != data.len() as f64 {
        return Err(format!(
            "its header says {declared} bytes, the data has {}",
            data.len()
        ));
    }
    let size = scalar.size();
    if !data.len().is_multiple_of(size) {
        return Err(format!(
            "{} bytes are not a whole number of {size}-byte values",
            data.len()
        ));
    }
    Ok(data
        .chunks_exact(size)
        .map(|b| scalar.decode(b, encoding.big_endian))
        .collect())
}

/// Standard base64 (with or without `=` padding), whitespace ignored.
fn base64(text: &str) -> Result<Vec<u8>, String> {
    let sextet = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 3);
    let (mut acc, mut bits, mut padding) = (0u32, 0u32, false);
    for (i, c) in text.bytes().enumerate() {
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'=' {
            padding = true;
            continue;
        }
        let v = sextet(c)
            .filter(|_| !padding)
            .ok_or_else(|| format!("byte {i} of its base64 text is {:?}", c as char))?;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding() {
        assert_eq!(base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64("aGVs\n bG8").unwrap(), b"hello");
        assert_eq!(base64("").unwrap(), b"");
        assert!(base64("aG=Vs").unwrap_err().contains("byte 3"));
        assert!(base64("a*").unwrap_err().contains("'*'"));
    }

    #[test]
    fn xml_scans_elements_attributes_and_text() {
        let root =
            xml("<?xml version=\"1.0\"?><!-- c --><a x='1' y=\"&lt;2&gt;\"><b/>t<!-- c -->u</a>\n")
                .unwrap();
        assert_eq!(root.name, "a");
        assert_eq!(root.attribute("y"), Some("<2>"));
        assert_eq!(root.children.len(), 1);
        assert_eq!(root.text, "tu");
        for (text, expected) in [
            ("<a><b></a>", "expected </b>, found </\"a\">"),
            ("<a>", "end of file inside <a>"),
            ("<a/><b/>", "a second root element"),
            ("<a x=1/>", "expected a quoted value"),
            ("</a>", "without an open element"),
            ("<a><![CDATA[x]]></a>", "found a DTD or CDATA section"),
        ] {
            let e = xml(text).unwrap_err();
            assert!(e.contains(expected), "{text}: {e}");
        }
        let deep = "<a>".repeat(MAX_DEPTH + 1);
        assert!(xml(&deep).unwrap_err().contains("nested deeper"));
    }
}
