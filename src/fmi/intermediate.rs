//! FMI 3.0 intermediate update and early return (docs/fmi.md, "FMI 3.0", "Intermediate update
//! and early return"): the importer's `intermediateUpdate` callback as an instance holds it, and
//! the [`StepControl`] every step runs under, which calls it where the model reports a
//! consistent intermediate state and turns an early-return request into the time the step ends
//! at. No physics here.

use super::c_types::*;
use super::instance::Logger;
use super::model::StepControl;
use crate::params::num;

/// The importer's callback of fmi3InstantiateCoSimulation, with its instance environment and
/// the importer's `earlyReturnAllowed`.
#[derive(Clone, Copy)]
pub struct IntermediateUpdate {
    environment: fmi3InstanceEnvironment,
    callback: fmi3IntermediateUpdateFn,
    early_return_allowed: bool,
}

// SAFETY: the instance only hands the importer's own environment pointer back to the importer's
// own callback, from the thread that called fmi3DoStep (as the logger does).
unsafe impl Send for IntermediateUpdate {}

impl IntermediateUpdate {
    /// `None` for a null callback: then nothing changes (no calls, no early return).
    pub fn new(
        environment: fmi3InstanceEnvironment,
        callback: fmi3IntermediateUpdateCallback,
        early_return_allowed: bool,
    ) -> Option<Self> {
        Some(Self {
            environment,
            callback: callback?,
            early_return_allowed,
        })
    }

    /// Calls the importer at FMU time `t` of a finished internal step (no variables to set or
    /// get: intermediateVariableSetRequested = intermediateVariableGetAllowed = false) and
    /// returns its earlyReturnTime if it requested an early return and may (canReturnEarly =
    /// earlyReturnAllowed). earlyReturnTime starts as `t`, so an importer that only sets
    /// earlyReturnRequested gets a return right there.
    fn call(&self, t: f64) -> Option<f64> {
        let can_return_early = if self.early_return_allowed {
            FMI3_TRUE
        } else {
            FMI3_FALSE
        };
        let mut requested: fmi3Boolean = FMI3_FALSE;
        let mut early_return_time = t;
        // SAFETY: the importer supplied this callback and environment for the instance's
        // lifetime; both out-pointers are valid for the call. `requested` is read as a byte, so
        // any value the importer writes is defined (non-zero = true).
        unsafe {
            (self.callback)(
                self.environment,
                t,
                FMI3_FALSE,
                FMI3_FALSE,
                FMI3_TRUE,
                can_return_early,
                &mut requested,
                &mut early_return_time,
            );
        }
        (self.early_return_allowed && requested != FMI3_FALSE).then_some(early_return_time)
    }
}

/// Where a step over [from, to] ends after an importer at intermediate time `t` asked to return
/// early at `requested`: there if it lies ahead of `t` (FMI 3.0, fmi3IntermediateUpdateCallback:
/// "If the earlyReturnTime is greater than the current intermediateUpdateTime, the FMU may
/// compute up to earlyReturnTime"), else at `t` (the model cannot go back). A request outside
/// [from, to] (where the standard restricts it) or not finite also ends the step at `t`; the
/// `Err` carries the warning for the log.
pub fn early_return_stop(requested: f64, t: f64, from: f64, to: f64) -> Result<f64, (f64, String)> {
    if !(requested.is_finite() && from <= requested && requested <= to) {
        return Err((
            t,
            format!(
                "earlyReturnTime = {} from the intermediateUpdate callback is invalid; valid: \
                 currentCommunicationPoint {} <= earlyReturnTime <= {} (the step's end); the \
                 step returns early at the intermediate time {}",
                num(requested),
                num(from),
                num(to),
                num(t)
            ),
        ));
    }
    Ok(requested.max(t))
}

/// The [`StepControl`] of one fmi2DoStep or fmi3DoStep from `from` to `to`: progress lines go to
/// the log, intermediate updates to the importer's callback (none in FMI 2.0, or with a null
/// callback: then the step always runs to its end).
pub struct StepReporter<'a> {
    logger: &'a Logger,
    intermediate: Option<IntermediateUpdate>,
    from: f64,
    to: f64,
    last: f64,
    stop: Option<f64>,
}

impl<'a> StepReporter<'a> {
    pub fn new(
        logger: &'a Logger,
        intermediate: Option<IntermediateUpdate>,
        from: f64,
        to: f64,
    ) -> Self {
        Self {
            logger,
            intermediate,
            from,
            to,
            last: from,
            stop: None,
        }
    }

    /// The time the latest early-return request ended the step at (`None`: no request).
    pub fn stop(&self) -> Option<f64> {
        self.stop
    }
}

impl StepControl for StepReporter<'_> {
    fn progress(&mut self, line: &str) {
        self.logger.progress(line);
    }

    fn intermediate_update(&mut self, t: f64) -> Option<f64> {
        let iu = self.intermediate?;
        if t.is_nan() {
            return None;
        }
        // The standard keeps intermediateUpdateTime inside the step and never decreasing.
        let t = t.clamp(self.last, self.to);
        self.last = t;
        let requested = iu.call(t)?;
        let stop = early_return_stop(requested, t, self.from, self.to).unwrap_or_else(
            |(stop, warning)| {
                self.logger.log(
                    fmi2Status::Warning,
                    "logStatusWarning",
                    &format!("fmi3DoStep: {warning}"),
                );
                stop
            },
        );
        self.stop = Some(stop);
        Some(stop)
    }
}

#[cfg(test)]
mod tests {
    use super::early_return_stop;

    #[test]
    fn an_early_return_ends_at_the_requested_time_if_ahead_else_at_the_intermediate_time() {
        // Ahead of the intermediate time 0.3 in the step [0, 1]: there.
        assert_eq!(early_return_stop(0.5, 0.3, 0.0, 1.0), Ok(0.5));
        assert_eq!(early_return_stop(1.0, 0.3, 0.0, 1.0), Ok(1.0));
        // Behind it (or at it): right here.
        assert_eq!(early_return_stop(0.2, 0.3, 0.0, 1.0), Ok(0.3));
        assert_eq!(early_return_stop(0.0, 0.3, 0.0, 1.0), Ok(0.3));
        assert_eq!(early_return_stop(0.3, 0.3, 0.0, 1.0), Ok(0.3));
        // Outside the step or not finite: here, with a warning naming the argument.
        for bad in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
            let (stop, warning) = early_return_stop(bad, 0.3, 0.0, 1.0).unwrap_err();
            assert_eq!(stop, 0.3);
            assert!(warning.contains("earlyReturnTime"), "{warning}");
        }
    }
}
