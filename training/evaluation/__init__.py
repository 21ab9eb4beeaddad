"""Evaluation models (paper section "Evaluation Models", appendix "Evaluation models").

`configuration` (EvalModelConfig and its presets), `data` (examples: 32 frames from the setter's
instruction to the end, the instruction's 16 ids, the solver's first answer's 10 ids, a success label),
`agents` (scripted solvers with deliberate failures that produce labelled training data), `modeling` (the
transformer evaluation model), `trainer` (balanced batches, BCE plus the full-episode language matching
loss), `metrics` (balanced accuracy, calibration, R² across agents).
"""
