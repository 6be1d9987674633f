//! Which of the project's JSON documents a file is — a bridge configuration, an absorber
//! design, an optimization study, a batch, a design chart, a study result or a checkpoint — recognized from its
//! top-level fields, so that a file given in the wrong place (a bridge configuration passed as
//! a study, a `result.json` passed as a design) is named for what it is, with what to do.

use serde_json::Value;

/// A kind of JSON document read or written by `aeroelastic` and `optimize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DocumentKind {
    Bridge,
    Design,
    Study,
    Batch,
    Chart,
    /// A least-mass sizing document (`optimize size`).
    Size,
    StudyResult,
    Checkpoint,
}

impl DocumentKind {
    /// The kind in words, with its article.
    pub fn description(self) -> &'static str {
        match self {
            DocumentKind::Bridge => "a bridge configuration",
            DocumentKind::Design => "an absorber design",
            DocumentKind::Study => "an optimization study",
            DocumentKind::Batch => "a batch of studies",
            DocumentKind::Chart => "a design chart",
            DocumentKind::Size => "a sizing document",
            DocumentKind::StudyResult => "a study result (result.json)",
            DocumentKind::Checkpoint => "an optimization checkpoint",
        }
    }

    /// The kind of a parsed document, from the fields only it has.
    pub fn of_value(v: &Value) -> Option<DocumentKind> {
        let m = v.as_object()?;
        let has = |k: &str| m.contains_key(k);
        if has("config_hash") && has("best_design") {
            Some(DocumentKind::StudyResult)
        } else if has("format") && has("phase") {
            Some(DocumentKind::Checkpoint)
        } else if has("studies") {
            Some(DocumentKind::Batch)
        } else if has("requirement") || has("mass_range") {
            Some(DocumentKind::Size)
        } else if has("mass_budgets") || has("viscoelastic_study") {
            Some(DocumentKind::Chart)
        } else if has("variables") || has("base_design") {
            Some(DocumentKind::Study)
        } else if has("deck") || has("cables") || has("aerodynamics") {
            Some(DocumentKind::Bridge)
        } else if has("clusters") {
            Some(DocumentKind::Design)
        } else {
            None
        }
    }

    /// The kind a parser expected, from the field names it knows (serde's "expected one of
    /// ..." list) or the one it missed.
    pub fn of_field_names(names: &[&str]) -> Option<DocumentKind> {
        let has = |k: &str| names.contains(&k);
        if has("variables") || has("base_design") {
            Some(DocumentKind::Study)
        } else if has("studies") {
            Some(DocumentKind::Batch)
        } else if has("requirement") || has("mass_range") {
            Some(DocumentKind::Size)
        } else if has("mass_budgets") || has("viscoelastic_study") {
            Some(DocumentKind::Chart)
        } else if has("deck") || has("cables") {
            Some(DocumentKind::Bridge)
        } else if has("clusters") {
            Some(DocumentKind::Design)
        } else {
            None
        }
    }
}

/// What to say when a document of kind `found` was given where `expected` belongs.
pub fn mismatch(found: DocumentKind, expected: DocumentKind) -> String {
    use DocumentKind::*;
    let advice = match (found, expected) {
        (Bridge, Study) => {
            "; a study names its bridge configuration in its `bridge` field: give a study \
             such as configs/optimize/quick-start.json"
        }
        (Design, Study) => {
            "; a study names its starting design in `base_design`: give a study such as \
             configs/optimize/quick-start.json"
        }
        (Batch, Study) => "; run a batch with --batch FILE",
        (Study, Batch) => "; run a single study without --batch",
        (Chart, _) => {
            "; run a chart with `optimize chart CHART`, its state with `optimize status CHART`"
        }
        (Design, Bridge) => "; give the bridge configuration first and the design with --design",
        (Bridge, Design) => "; give it as the first argument (CONFIG), not with --design",
        (StudyResult, Design) => "; its best design is best_design.json in the same folder",
        (Study, Bridge) | (Study, Design) => "; run studies with `optimize STUDY`",
        (Size, _) => "; run it with `optimize size SPEC`, its state with `optimize status SPEC`",
        (Checkpoint, _) => "; rerun the study (`optimize STUDY --out DIR`) to resume from it",
        _ => "",
    };
    format!(
        "this is {}, not {}{advice}",
        found.description(),
        expected.description()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn recognizes_each_kind_by_its_fields() {
        let k = |v: Value| DocumentKind::of_value(&v);
        assert_eq!(
            k(json!({"name": "r", "deck": {}})),
            Some(DocumentKind::Bridge)
        );
        assert_eq!(
            k(json!({"name": "d", "clusters": []})),
            Some(DocumentKind::Design)
        );
        assert_eq!(
            k(json!({"name": "s", "bridge": "b", "base_design": "d", "variables": []})),
            Some(DocumentKind::Study)
        );
        assert_eq!(k(json!({"studies": []})), Some(DocumentKind::Batch));
        assert_eq!(
            k(json!({"name": "c", "mass_budgets": [0.01], "stroke_limits_m": [null]})),
            Some(DocumentKind::Chart)
        );
        assert_eq!(
            k(json!({"name": "s", "requirement": {}, "viscoelastic_study": "v.json"})),
            Some(DocumentKind::Size)
        );
        assert_eq!(
            k(json!({"config_hash": "x", "best_design": {}})),
            Some(DocumentKind::StudyResult)
        );
        assert_eq!(k(json!({"name": "n"})), None);
        assert_eq!(
            DocumentKind::of_field_names(&["name", "bridge", "base_design", "variables"]),
            Some(DocumentKind::Study)
        );
    }
}
