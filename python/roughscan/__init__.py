"""roughscan: ground roughness from a laser stripe and a camera, in Python.

The C++ core of the roughscan testbed (docs/python.md): multiscale roughness of profiles
(analyze), laser stripe extraction (extract_stripe, extract_stripe_rows), scenarios
(Scenario.load), the simulator with its ground truth (Simulator, Frame), the measuring
pipeline stage by stage (Pipeline) and whole runs (run). numpy arrays go in and out without
copies where the layout allows; heavy calls release the GIL; bad input raises ValueError
(a missing file FileNotFoundError) with the command line's one-line message.
"""
from ._core import (
    Frame,
    MultiscaleVariance,
    Pipeline,
    Profile,
    Result,
    RunningAverage,
    Scenario,
    Simulator,
    analyze,
    extract_stripe,
    extract_stripe_rows,
    run,
)

__all__ = [
    "Frame",
    "MultiscaleVariance",
    "Pipeline",
    "Profile",
    "Result",
    "RunningAverage",
    "Scenario",
    "Simulator",
    "analyze",
    "extract_stripe",
    "extract_stripe_rows",
    "run",
]
