//! The provenance of a run from the parsed command line, one mechanism for every command: clap's
//! matches of the (sub)command hold every option's effective value, defaults included, and the
//! definition names them all (so an option added to any command is recorded without a list).

use std::collections::BTreeMap;

use clap::ArgMatches;
use clap::parser::ValueSource;
use rebound_host::report::provenance::{Provenance, Setting};

/// The provenance of `matches`, the matches of the whole command line `cli`.
pub fn of(cli: &clap::Command, matches: &ArgMatches) -> Provenance {
    let mut tool = vec![cli.get_name().to_string()];
    let (mut cmd, mut m) = (cli, matches);
    while let Some((name, sub)) = m.subcommand() {
        let Some(c) = cmd.find_subcommand(name) else {
            break;
        };
        tool.push(name.to_string());
        (cmd, m) = (c, sub);
    }
    let command = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    Provenance::new(&tool.join(" "), command, settings(cmd, m))
}

/// Every argument of `cmd` but help and version, by its long name (positionals by id).
fn settings(cmd: &clap::Command, m: &ArgMatches) -> BTreeMap<String, Setting> {
    cmd.get_arguments()
        .filter(|a| !matches!(a.get_id().as_str(), "help" | "version"))
        .map(|a| {
            let id = a.get_id().as_str();
            let name = a.get_long().unwrap_or(id).to_string();
            (name, setting(a, m, id))
        })
        .collect()
}

fn setting(arg: &clap::Arg, m: &ArgMatches, id: &str) -> Setting {
    let values: Vec<String> = m
        .get_raw(id)
        .map(|v| v.map(|s| s.to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    let flag = matches!(
        arg.get_action(),
        clap::ArgAction::SetTrue | clap::ArgAction::SetFalse
    );
    let many = matches!(
        arg.get_action(),
        clap::ArgAction::Append | clap::ArgAction::Count
    ) || arg.get_num_args().is_some_and(|n| n.max_values() > 1);
    match (flag, many, values.as_slice()) {
        (true, _, [v]) => Setting::Flag(v == "true"),
        (true, _, _) => Setting::Flag(m.value_source(id) == Some(ValueSource::CommandLine)),
        (false, true, _) => Setting::List(values),
        (false, false, [v]) => Setting::Text(v.clone()),
        (false, false, []) => Setting::Unset(None),
        (false, false, _) => Setting::List(values),
    }
}
