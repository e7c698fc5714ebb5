//! Bounds on what the URDF importer reads, checked before the XML parser (which recurses once
//! per nested element) sees the text: a hostile file is refused with an error, never a stack
//! overflow.

use crate::error::SpecError;

/// Deepest element nesting accepted. A URDF nests five levels (`robot`, `link`, `visual`,
/// `geometry`, `mesh`); xacro output and vendor extensions add a few.
pub const MAX_URDF_DEPTH: usize = 256;

/// Largest URDF text accepted, bytes (the largest robot descriptions are a few MB).
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// Refuses a text longer than [`MAX_URDF_BYTES`] or whose elements nest deeper than
/// [`MAX_URDF_DEPTH`]. Comments, processing instructions, CDATA and declarations are skipped;
/// quoted attribute values may hold `<`, `>` and `/`. Linear in the text.
pub(super) fn check_size_and_depth(text: &str) -> Result<(), SpecError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(SpecError::invalid("urdf", format!("{} bytes; at most {MAX_URDF_BYTES} are read", text.len())));
    }
    let bytes = text.as_bytes();
    let (mut depth, mut i) = (0usize, 0usize);
    while let Some(offset) = bytes[i..].iter().position(|&b| b == b'<') {
        let start = i + offset;
        let rest = &text[start..];
        let skip_to = |end: &str| rest.find(end).map_or(bytes.len(), |k| start + k + end.len());
        i = if rest.starts_with("<!--") {
            skip_to("-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to("]]>")
        } else if rest.starts_with("<?") {
            skip_to("?>")
        } else if rest.starts_with("<!") {
            skip_to(">")
        } else {
            let end = tag_end(bytes, start);
            if rest.starts_with("</") {
                depth = depth.saturating_sub(1);
            } else if !(end >= start + 3 && bytes[end - 2] == b'/') {
                // An opening tag (`<a>`), not a self-closing one (`<a/>`): one level deeper.
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    let reason = format!("elements nest deeper than {MAX_URDF_DEPTH} levels");
                    return Err(SpecError::invalid("urdf", reason));
                }
            }
            end
        };
    }
    Ok(())
}

/// Index just past the `>` that closes the tag opening at `start` (quoted values skipped), or
/// the text's end.
fn tag_end(bytes: &[u8], start: usize) -> usize {
    let mut quote: Option<u8> = None;
    for (k, &b) in bytes.iter().enumerate().skip(start + 1) {
        match (quote, b) {
            (Some(q), _) if b == q => quote = None,
            (Some(_), _) => {}
            (None, b'"' | b'\'') => quote = Some(b),
            (None, b'>') => return k + 1,
            _ => {}
        }
    }
    bytes.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(levels: usize) -> String {
        format!("{}{}", "<a x='>/'>".repeat(levels), "</a>".repeat(levels))
    }

    #[test]
    fn a_real_urdf_nesting_passes_and_a_deep_one_is_refused() {
        let urdf = "<?xml version='1.0'?><!-- <deep> --><robot name='r'><link name='a'><visual>\
                    <geometry><box size='1 1 1'/></geometry></visual></link></robot>";
        assert!(check_size_and_depth(urdf).is_ok());
        assert!(check_size_and_depth(&nested(MAX_URDF_DEPTH)).is_ok());
        let err = check_size_and_depth(&nested(MAX_URDF_DEPTH + 1)).unwrap_err();
        assert!(err.to_string().contains("nest deeper"), "{err}");
        assert!(check_size_and_depth(&nested(1_000_000)).is_err(), "a million levels: refused, no overflow");
    }

    #[test]
    fn self_closing_elements_do_not_nest() {
        let flat = format!("<robot>{}</robot>", "<link name='l'/>".repeat(10 * MAX_URDF_DEPTH));
        assert!(check_size_and_depth(&flat).is_ok());
    }
}
