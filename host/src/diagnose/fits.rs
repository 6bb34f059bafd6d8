//! The fits of one diagnosis on the calibration part: the calibrated base, each candidate effect
//! fitted jointly with the base parameters, each model-form variant with the continuous base
//! parameters re-fitted for it (the best variant of each model-form candidate kept).

use rayon::prelude::*;

use super::calibrate::{Objective, Point, Search};
use super::forms::forms;
use super::{Options, Param};
use crate::effects::Effect;

/// What a fitted candidate is.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Kind {
    Effect(Effect),
    /// A model-form candidate and its variant's label.
    Form(String, String),
}

impl Kind {
    pub fn name(&self) -> String {
        match self {
            Kind::Effect(e) => e.name().into(),
            Kind::Form(n, _) => n.clone(),
        }
    }
}

/// A fitted candidate and its calibration objective [fitted, at the calibrated base].
#[derive(Clone, Debug)]
pub(super) struct Fitted {
    pub kind: Kind,
    pub point: Point,
    pub calibration: [f64; 2],
}

/// The calibrated base (the own base when nothing is calibrated), the best point of every variant
/// of each discrete calibrated parameter, and the fitted candidates in the order of
/// `opt.candidates` followed by the model-form candidates (none without calibration).
pub(super) struct Fits {
    pub cal: Point,
    pub variants: Vec<(Param, Vec<Point>)>,
    pub fitted: Vec<Fitted>,
}

/// `done` is called once per candidate effect fitted (in any order).
pub(super) fn fit_all(
    obj: &Objective<'_>,
    search: &Search,
    own: Point,
    opt: &Options,
    done: &(dyn Fn() + Sync),
) -> Fits {
    let params = &opt.calibrate;
    let (cal, variants) = if params.is_empty() {
        (
            Point {
                value: obj(&own.base, &own.fx),
                ..own
            },
            Vec::new(),
        )
    } else {
        search.calibrate(obj, own, params)
    };
    // Candidates in parallel (each fit is deterministic, so the order of work does not matter).
    let mut fitted: Vec<Fitted> = opt
        .candidates
        .par_iter()
        .map(|&e| {
            let p = search.joint(obj, cal, e, params);
            done();
            Fitted {
                kind: Kind::Effect(e),
                point: p,
                calibration: [p.value, cal.value],
            }
        })
        .collect();
    if !params.is_empty() {
        let tried: Vec<Fitted> = forms(&cal, opt)
            .into_par_iter()
            .map(|form| {
                let start = Point {
                    value: obj(&form.start.base, &form.start.fx),
                    ..form.start
                };
                let p = search.round(obj, start, params);
                Fitted {
                    kind: Kind::Form(form.name, form.variant),
                    point: p,
                    calibration: [p.value, cal.value],
                }
            })
            .collect();
        // The best variant of each model-form candidate (first seen order).
        let mut names: Vec<String> = tried.iter().map(|t| t.kind.name()).collect();
        names.dedup();
        for n in names {
            if let Some(best) = tried
                .iter()
                .filter(|t| t.kind.name() == n)
                .min_by(|a, b| a.point.value.total_cmp(&b.point.value))
            {
                fitted.push(best.clone());
            }
        }
    }
    Fits {
        cal,
        variants,
        fitted,
    }
}
