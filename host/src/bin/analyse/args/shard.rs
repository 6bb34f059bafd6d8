//! `--shard K/N` (simulate, the self-check) and `--shard auto`, which reads the job array of the
//! batch scheduler (docs/cluster.md): Slurm's `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT`,
//! with the array's first index `SLURM_ARRAY_TASK_MIN` (0 when unset) and its step
//! `SLURM_ARRAY_TASK_STEP` (1 when unset): K = (ID - MIN) / STEP + 1, N = COUNT. Other
//! schedulers set these variables from their own in the job script (docs/cluster.md).

use rebound_host::simulation::output::Shard;

/// `K/N` or `auto` (from the environment).
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    if s.trim() == "auto" {
        return from_env(|name| std::env::var(name).ok());
    }
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N or auto, got `{s}`"))?;
    let k: u64 = k.trim().parse().map_err(|_| format!("bad K in `{s}`"))?;
    let of: u64 = n.trim().parse().map_err(|_| format!("bad N in `{s}`"))?;
    if k == 0 || k > of {
        return Err(format!("need 1 <= K <= N, got `{s}`"));
    }
    Ok(Shard { k, of })
}

/// The shard of a Slurm array task, the variables read through `var`.
fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let number = |name: &str, default: Option<u64>| -> Result<u64, String> {
        match var(name) {
            Some(v) => v
                .trim()
                .parse::<u64>()
                .map_err(|_| format!("--shard auto: {name} is `{v}`, not a whole number >= 0")),
            None => default.ok_or_else(|| {
                format!(
                    "--shard auto: {name} is not set (run inside a Slurm job array, \
                     `sbatch --array=1-N`, or set SLURM_ARRAY_TASK_ID and \
                     SLURM_ARRAY_TASK_COUNT; docs/cluster.md maps other schedulers)"
                )
            }),
        }
    };
    let id = number("SLURM_ARRAY_TASK_ID", None)?;
    let count = number("SLURM_ARRAY_TASK_COUNT", None)?;
    let min = number("SLURM_ARRAY_TASK_MIN", Some(0))?;
    let step = number("SLURM_ARRAY_TASK_STEP", Some(1))?;
    if count == 0 || step == 0 {
        return Err(format!(
            "--shard auto: SLURM_ARRAY_TASK_COUNT {count} and SLURM_ARRAY_TASK_STEP {step} \
             must be at least 1"
        ));
    }
    if id < min || (id - min) % step != 0 || (id - min) / step >= count {
        return Err(format!(
            "--shard auto: task {id} is not one of the {count} tasks {min}, {}, ... (step \
             {step}) of the array (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT)",
            min + step
        ));
    }
    Ok(Shard {
        k: (id - min) / step + 1,
        of: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: &[(&str, &str)]) -> Result<Shard, String> {
        from_env(|name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn slurm_tasks_map_to_shards_from_any_offset() {
        let one_based = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ];
        assert_eq!(env(&one_based), Ok(Shard { k: 3, of: 4 }));
        let zero = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(env(&zero), Ok(Shard { k: 1, of: 4 }));
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "110"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "100"),
            ("SLURM_ARRAY_TASK_STEP", "5"),
        ];
        assert_eq!(env(&stepped), Ok(Shard { k: 3, of: 3 }));
    }

    #[test]
    fn missing_or_bad_variables_are_named() {
        let e = env(&[("SLURM_ARRAY_TASK_COUNT", "4")]).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID is not set"), "{e}");
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ])
        .unwrap_err();
        assert!(e.contains("`x`"), "{e}");
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ])
        .unwrap_err();
        assert!(e.contains("task 5 is not one of the 4"), "{e}");
        assert!(parse_shard("0/3").is_err() && parse_shard("2/3").is_ok());
    }
}
