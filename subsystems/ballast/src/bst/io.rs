//! Reading geometry statistics from `.bst` text or a file, with located errors, and writing
//! them back as TOML.

use std::path::Path;

use super::error::BstError;
use super::locate::{element_at, line_column, locate};
use super::schema::{BST_VERSION, GeometryStats};

// the element a syntax error is in (the table in force and the key whose value is being
// read), as the model files' reader finds it; `None` when the text is TOML
fn syntax_element(text: &str) -> Option<String> {
    match mbs_models::Source::parse(text, Path::new("")) {
        Ok(_) => None,
        Err(e) => Some(e.location().path.clone()).filter(|p| !p.is_empty()),
    }
}

// the key a "missing field `k`" message is about: at the top level of the file, the missing
// key itself is the element
fn missing_key(message: &str) -> Option<String> {
    let rest = message.trim().strip_prefix("missing field `")?;
    rest.split('`').next().map(str::to_string)
}

impl GeometryStats {
    /// Parses and validates a `.bst` document.
    ///
    /// TOML syntax errors, unknown keys and wrongly typed values give [`BstError::Toml`] with the
    /// line, the column and, where it can be found, the element's path; validation errors are
    /// wrapped in [`BstError::At`] with the position of the offending value.
    pub fn from_toml_str(text: &str) -> Result<GeometryStats, BstError> {
        let stats: GeometryStats = toml::from_str(text).map_err(|e| {
            let span = e.span();
            let (line, column) = match &span {
                Some(s) => {
                    let (l, c) = line_column(text, s.start);
                    (Some(l), Some(c))
                }
                None => (None, None),
            };
            BstError::Toml {
                line,
                column,
                element: syntax_element(text)
                    .or_else(|| span.and_then(|s| element_at(text, s.start)))
                    .or_else(|| missing_key(e.message())),
                message: e.message().trim().to_string(),
            }
        })?;
        stats.validate().map_err(|error| {
            match error.element().and_then(|path| locate(text, path)) {
                Some(offset) => {
                    let (line, column) = line_column(text, offset);
                    BstError::At {
                        line,
                        column,
                        error: Box::new(error),
                    }
                }
                None => error,
            }
        })?;
        Ok(stats)
    }

    /// Reads, parses and validates a `.bst` file; errors are wrapped in [`BstError::File`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<GeometryStats, BstError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| BstError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        GeometryStats::from_toml_str(&text).map_err(|error| BstError::File {
            path: path.to_path_buf(),
            error: Box::new(error),
        })
    }

    /// Writes the statistics as a `.bst` document that [`GeometryStats::from_toml_str`] reads
    /// back to an equal value (floats are written with round-trip precision).
    pub fn to_toml_string(&self) -> Result<String, BstError> {
        let body = toml::to_string(self).map_err(|e| BstError::Write {
            message: e.to_string(),
        })?;
        Ok(format!(
            "# geometry statistics of particles (.bst), format version {BST_VERSION}\n\
             # sizes in m, densities in kg/m^3, angles in degrees; rates: rows = vertical \
             sizes, columns = horizontal sizes\n\n{body}"
        ))
    }
}
