//! A warmed-up `Analyzer` does not allocate: repeated analysis of snapshots of the same size
//! reuses its cell list, union-find, per-aggregate and flow buffers. Counted with a global
//! allocator wrapper (this test binary only, counting on the calling thread).

use chargedgas::analysis::synthetic::{random_walk_gas, SplitMix64};
use chargedgas::analysis::{AggregateRule, AnalysisParams, Analyzer, Request};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn warm_analyzer_does_not_allocate() {
    let mut rng = SplitMix64::new(1);
    let first = random_walk_gas(5000, 40, 0.076, 1.0, &mut rng);
    let second = random_walk_gas(5000, 40, 0.076, 1.0, &mut rng);
    for rule in [AggregateRule::Distance, AggregateRule::Bound] {
        let mut a = Analyzer::new(AnalysisParams {
            flow_cell: 4.0,
            aggregate_rule: rule,
            ..AnalysisParams::default()
        })
        .unwrap();
        let cold = allocations();
        let warm = a.analyze(&first.view(), &Request::ALL).unwrap();
        assert!(
            allocations() > cold,
            "the counter sees the first call's buffers"
        );
        // Warm up on the second too: its largest cluster (histogram length) may differ.
        let _ = a.analyze(&second.view(), &Request::ALL).unwrap();
        let before = allocations();
        let again = a.analyze(&first.view(), &Request::ALL).unwrap();
        let _ = a.analyze(&second.view(), &Request::ALL).unwrap();
        let after = allocations();
        assert_eq!(
            after - before,
            0,
            "{rule:?}: allocations during warm analyses"
        );
        assert_eq!(warm, again);
        assert!(
            warm.aggregates < 5000 && warm.largest_cluster > 1,
            "{rule:?}"
        );
        if rule == AggregateRule::Distance {
            assert!(warm.largest_cluster > 40);
        }
    }
}
