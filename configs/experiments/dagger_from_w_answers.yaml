# DAgger as `dagger_from_w_condense.yaml` (issue 25; `make dagger-answers-vs-bc`), and the expert labels its
# answer on every step from when its plan answers until the agent has said it (`dagger_answer_until_said`):
# answering once, as in a demonstration, it gave 1-6 answer labels in 6,000 online steps of the clone this
# starts from, which did not answer for hundreds of steps after it would have; labelled until said, 375-541
# (docs/experiments/solver-competence.md, "What the expert labels"). Same budget, same pairing.
base: dagger_from_w_condense.yaml
out: runs/dagger_from_w_answers
dagger_answer_until_said: true
