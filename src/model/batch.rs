//! Runs of aircraft, [`LANES`] at a time: per-aircraft values computed in vector lanes for
//! every batch whose models share their options, one by one otherwise and for the rest of
//! the run. The step ([`crate::step`]) and the engine's observations (Table 1.2's outputs at
//! t_k, `systems/observe.rs`) run through it.

use crate::flight_model::FlightModel;
use crate::maths::lanes::{run_on, InstructionSet, LaneKernel, LANES};
use crate::maths::F64s;

/// The constants of the last batch in lanes, gathered again only when a batch flies other
/// models (a fleet of one aircraft type gathers them once per run of rows).
#[derive(Default)]
pub struct BatchModels {
    last: Option<KeptBatch>,
}

impl BatchModels {
    /// The batch's models in lanes, or `None` when they do not share their options.
    #[inline(always)]
    pub fn of(&mut self, models: [&FlightModel; LANES]) -> Option<&FlightModel<F64s>> {
        let identities = identities(models);
        self.last.get_or_insert_with(|| KeptBatch::gathered(identities, models)).refreshed(identities, models)
    }

    /// [`Self::of`], keeping the constants of a batch that mixes models in `slot` from one
    /// tick to the next; a batch of one model goes through [`Self::of`] (the next batch
    /// usually flies it too, and a slot per batch of a one-type fleet would only cost memory).
    #[inline(always)]
    pub fn of_kept<'a>(&'a mut self, slot: Option<&'a mut LaneSlot>, models: [&FlightModel; LANES]) -> Option<&'a FlightModel<F64s>> {
        let identities = identities(models);
        match slot {
            Some(slot) if identities.iter().any(|&identity| identity != identities[0]) => slot.of(identities, models),
            _ => self.of(models),
        }
    }
}

/// The gathered constants of one batch that mixes models ([`BatchModels::of_kept`]), kept
/// across ticks: a dispersed Monte Carlo fleet flies a model per aircraft, and gathering
/// them at every step took a third of such a study's time (10.0 against 15.0 M
/// aircraft-steps/s for the same study without dispersions). Valid while the batch flies the
/// models at the same addresses: whoever keeps slots between ticks must clear them when
/// the models may have changed (the engine does when its model table changes).
#[derive(Default)]
pub struct LaneSlot(Option<Box<KeptBatch>>);

/// The models' addresses, lane by lane: what a [`LaneSlot`] knows its batch by.
#[inline(always)]
fn identities(models: [&FlightModel; LANES]) -> [usize; LANES] {
    models.map(|model| std::ptr::from_ref(model) as usize)
}

/// A batch's models' addresses and their constants in lanes (`None`: the models do not
/// share their options, the batch flies one by one): what [`BatchModels`] holds for the
/// last batch and a [`LaneSlot`] for its batch across ticks.
struct KeptBatch {
    identities: [usize; LANES],
    model: Option<FlightModel<F64s>>,
}

impl KeptBatch {
    #[inline(always)]
    fn gathered(identities: [usize; LANES], models: [&FlightModel; LANES]) -> Self {
        KeptBatch { identities, model: FlightModel::gather(models) }
    }

    /// The constants for `models`: these, unless they were gathered from other models
    /// (lane by lane), in which case they are gathered again.
    #[inline(always)]
    fn refreshed(&mut self, identities: [usize; LANES], models: [&FlightModel; LANES]) -> Option<&FlightModel<F64s>> {
        if self.identities != identities {
            *self = KeptBatch::gathered(identities, models);
        }
        self.model.as_ref()
    }
}

impl LaneSlot {
    /// The constants this slot keeps, if it keeps them for exactly `models` (lane by lane).
    #[inline(always)]
    pub fn kept(&self, models: [&FlightModel; LANES]) -> Option<&FlightModel<F64s>> {
        let identities = identities(models);
        self.0.as_ref().filter(|kept| kept.identities == identities).and_then(|kept| kept.model.as_ref())
    }

    #[inline(always)]
    fn of(&mut self, identities: [usize; LANES], models: [&FlightModel; LANES]) -> Option<&FlightModel<F64s>> {
        self.0.get_or_insert_with(|| Box::new(KeptBatch::gathered(identities, models))).refreshed(identities, models)
    }
}

/// One value per aircraft of a run of rows. `batch` must give, lane by lane, exactly the
/// bits of `one` (it calls the same generic block functions over [`F64s`]).
pub trait RowKernel {
    type Out;
    /// The model aircraft `row` flies.
    fn model(&self, row: usize) -> &FlightModel;
    /// The value of aircraft `row` on its own.
    fn one(&self, row: usize) -> Self::Out;
    /// The values of aircraft `first_row..first_row + LANES`, which fly `model` in lanes.
    fn batch(&self, model: &FlightModel<F64s>, first_row: usize) -> [Self::Out; LANES];
}

/// Fills `out[i]` with `kernel`'s value of row `first_row + i`, in lanes compiled for
/// `set` (one the CPU has; any other runs the baseline). The bits never depend on `set`,
/// nor on where the run starts.
pub fn compute_rows<K: RowKernel>(set: InstructionSet, kernel: &K, first_row: usize, out: &mut [K::Out]) {
    run_on(set, Rows { kernel, first_row, out });
}

struct Rows<'a, K: RowKernel> {
    kernel: &'a K,
    first_row: usize,
    out: &'a mut [K::Out],
}

impl<K: RowKernel> LaneKernel for Rows<'_, K> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let Rows { kernel, first_row, out } = self;
        let mut models = BatchModels::default();
        let rest_first = first_row + out.len() / LANES * LANES;
        let mut batches = out.chunks_exact_mut(LANES);
        for (index, values) in batches.by_ref().enumerate() {
            let first = first_row + index * LANES;
            match models.of(std::array::from_fn(|lane| kernel.model(first + lane))) {
                Some(model) => {
                    for (slot, value) in values.iter_mut().zip(kernel.batch(model, first)) {
                        *slot = value;
                    }
                }
                None => values.iter_mut().enumerate().for_each(|(lane, slot)| *slot = kernel.one(first + lane)),
            }
        }
        for (offset, slot) in batches.into_remainder().iter_mut().enumerate() {
            *slot = kernel.one(rest_first + offset);
        }
    }
}
