"""robutt_sweep: seeded scenario families and sweeps of robutt-sim over them.

    robutt_sweep.families.FAMILIES[name].generate(seed, index, params) -> scenario XML text

See docs/sweep.md.
"""
