//! How a result was made: the tool and its build, the command line, every option's effective
//! value and the seed. Every JSON result of `analyse` (and render's `scenario.toml`) carries one
//! as `provenance` (docs/provenance.md).
//!
//! `analyse merge` joins shards whose provenance agrees but for the options that name the shard
//! ([`SHARD_SETTINGS`]); the merged result's provenance is the shards' with those options set as
//! the merge gives them, so it equals the one-run result's but for `command` and `out`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The package version of the build.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The commit the build was made from (`git describe --always --dirty` at build time, `unknown`
/// without git; host/build.rs).
pub const GIT: &str = env!("REBOUND_GIT");

/// The options that differ between the shards of one run, and so between a merged result and the
/// one-run result: where the run writes, and which slice it is.
pub const SHARD_SETTINGS: [&str; 2] = ["out", "shard"];

/// One option's effective value: a flag's `true`/`false`, the text of a value (as given, or the
/// default), a list for repeatable options, or unset (an optional option without a default:
/// what it stands for is decided from the data or the scenario, and reported beside it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Setting {
    Flag(bool),
    Text(String),
    List(Vec<String>),
    /// JSON `null`; left out of TOML (which has no null).
    Unset(Option<()>),
}

/// The provenance of one result (see the module's text).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `analyse COMMAND` (with the subcommand, e.g. `analyse bench dem`).
    pub tool: String,
    pub version: String,
    pub git: String,
    /// The command line as given (the program name first).
    pub command: Vec<String>,
    /// Every option of the command by its long name (positional arguments by their value name),
    /// with its effective value.
    pub settings: BTreeMap<String, Setting>,
    /// The seed the run's random draws derive from, where it has one.
    pub seed: Option<u64>,
}

impl Provenance {
    /// The provenance of `tool` run as `command` with `settings`, built by this binary.
    pub fn new(tool: &str, command: Vec<String>, settings: BTreeMap<String, Setting>) -> Self {
        let seed = match settings.get("seed") {
            Some(Setting::Text(s)) => s.parse().ok(),
            _ => None,
        };
        Self {
            tool: tool.to_string(),
            version: VERSION.to_string(),
            git: GIT.to_string(),
            command,
            settings,
            seed,
        }
    }

    /// The settings without the ones that name a shard ([`SHARD_SETTINGS`]).
    fn batch_settings(&self) -> BTreeMap<&str, &Setting> {
        self.settings
            .iter()
            .filter(|(k, _)| !SHARD_SETTINGS.contains(&k.as_str()))
            .map(|(k, v)| (k.as_str(), v))
            .collect()
    }

    /// The provenance of the merge of shards `parts` written to `out` by `command`: the shards'
    /// (which must agree on tool, build, seed and every setting but [`SHARD_SETTINGS`]) with
    /// `shard` unset, `out` the merge's and `command` the merge's command line. Errors name what
    /// differs.
    pub fn merged(parts: &[&Provenance], command: &[String], out: &str) -> Result<Self, String> {
        let Some(first) = parts.first() else {
            return Err("no shard to merge".into());
        };
        for p in &parts[1..] {
            if (&p.tool, &p.version, &p.git) != (&first.tool, &first.version, &first.git) {
                return Err(format!(
                    "the shards were made by different tools or builds ({} {} {} and {} {} {})",
                    first.tool, first.version, first.git, p.tool, p.version, p.git
                ));
            }
            let (a, b) = (first.batch_settings(), p.batch_settings());
            if a != b || p.seed != first.seed {
                let differ: Vec<&str> = a
                    .keys()
                    .chain(b.keys())
                    .copied()
                    .filter(|k| a.get(k) != b.get(k))
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect();
                return Err(format!(
                    "the shards were run with different options ({})",
                    if differ.is_empty() {
                        "seed".to_string()
                    } else {
                        differ.join(", ")
                    }
                ));
            }
        }
        let mut merged = (*first).clone();
        merged.command = command.to_vec();
        if merged.settings.contains_key("shard") {
            merged.settings.insert("shard".into(), Setting::Unset(None));
        }
        merged
            .settings
            .insert("out".into(), Setting::Text(out.to_string()));
        Ok(merged)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shard(k: &str, out: &str) -> Provenance {
        let settings = [
            ("seed", Setting::Text("5".into())),
            ("n", Setting::Text("11".into())),
            ("shard", Setting::Text(k.into())),
            ("out", Setting::Text(out.into())),
            ("no-plots", Setting::Flag(false)),
            ("effect", Setting::List(vec![])),
            ("vn", Setting::Unset(None)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Provenance::new(
            "analyse simulate",
            vec!["analyse".into(), "simulate".into()],
            settings,
        )
    }

    #[test]
    fn the_seed_and_the_build_are_recorded() {
        let p = shard("1/2", "a");
        assert_eq!(p.seed, Some(5));
        assert_eq!(p.version, env!("CARGO_PKG_VERSION"));
        assert!(!p.git.is_empty());
        let json = serde_json::to_value(&p).unwrap();
        assert_eq!(json["settings"]["vn"], serde_json::Value::Null);
        assert_eq!(json["settings"]["no-plots"], serde_json::Value::Bool(false));
        let back: Provenance = serde_json::from_value(json).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn toml_leaves_unset_options_out() {
        #[derive(Serialize)]
        struct File {
            provenance: Provenance,
        }
        let text = toml::to_string(&File {
            provenance: shard("1/2", "a"),
        })
        .unwrap();
        assert!(
            text.contains("n = \"11\"") && !text.contains("vn"),
            "{text}"
        );
    }

    #[test]
    fn shards_merge_into_the_one_run_provenance_but_for_out_and_command() {
        let (a, b) = (shard("1/2", "s1"), shard("2/2", "s2"));
        let cmd = vec!["analyse".to_string(), "merge".to_string()];
        let m = Provenance::merged(&[&a, &b], &cmd, "m").unwrap();
        assert_eq!(m.settings["shard"], Setting::Unset(None));
        assert_eq!(m.settings["out"], Setting::Text("m".into()));
        assert_eq!(m.command, cmd);
        let mut other = shard("2/2", "s2");
        other
            .settings
            .insert("n".into(), Setting::Text("12".into()));
        let e = Provenance::merged(&[&a, &other], &cmd, "m").unwrap_err();
        assert!(e.contains("(n)"), "{e}");
    }
}
