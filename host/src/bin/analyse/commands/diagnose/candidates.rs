//! `--candidates`: effects by the library's names (`effects::ALL`), or `all`.

use std::ffi::OsStr;
use std::sync::LazyLock;

use clap::ValueEnum;
use clap::builder::{EnumValueParser, PossibleValue, TypedValueParser};
use rebound_host::effects::{ALL, Effect};

/// `--candidates`: an effect by the library's name, or `all`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Candidate {
    One(Effect),
    All,
}

static CANDIDATES: LazyLock<Vec<Candidate>> = LazyLock::new(|| {
    ALL.iter()
        .map(|&e| Candidate::One(e))
        .chain([Candidate::All])
        .collect()
});

impl ValueEnum for Candidate {
    fn value_variants<'a>() -> &'a [Self] {
        &CANDIDATES
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(match self {
            Candidate::One(e) => e.name(),
            Candidate::All => "all",
        }))
    }
}

/// Parses a candidate as clap's enum parser does, after trimming (`--candidates "drag, lens"`).
#[derive(Clone, Debug)]
pub struct TrimmedCandidate;

impl TypedValueParser for TrimmedCandidate {
    type Value = Candidate;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<Candidate, clap::Error> {
        let value = value.to_str().map_or(value, |v| OsStr::new(v.trim()));
        EnumValueParser::<Candidate>::new().parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            Candidate::value_variants()
                .iter()
                .filter_map(Candidate::to_possible_value),
        ))
    }
}

/// The candidate effects of `--candidates` (all when absent or when `all` is among them).
pub fn candidates(list: &Option<Vec<Candidate>>) -> Vec<Effect> {
    match list {
        Some(v) if !v.contains(&Candidate::All) => v
            .iter()
            .filter_map(|c| match c {
                Candidate::One(e) => Some(*e),
                Candidate::All => None,
            })
            .collect(),
        _ => ALL.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidate_names_are_the_library_effects_and_all() {
        let names: Vec<String> = Candidate::value_variants()
            .iter()
            .map(|c| c.to_possible_value().unwrap().get_name().to_string())
            .collect();
        let mut want: Vec<String> = ALL.iter().map(|e| e.name().to_string()).collect();
        want.push("all".into());
        assert_eq!(names, want);
        assert_eq!(candidates(&None), ALL.to_vec());
        let some = Some(vec![
            Candidate::One(Effect::Lens),
            Candidate::One(Effect::Drag),
        ]);
        assert_eq!(candidates(&some), vec![Effect::Lens, Effect::Drag]);
        let with_all = Some(vec![Candidate::One(Effect::Lens), Candidate::All]);
        assert_eq!(candidates(&with_all), ALL.to_vec());
    }
}
