"""The rules the server checks across fields, which a JSON Schema cannot write.

`scripts/fuzz-api` loads this module as schemathesis' hooks (SCHEMATHESIS_HOOKS) in its
positive-data run. A request the schema allows may still break one of these rules; the server
then answers 422 naming the field and the reason. Such an answer is dropped from the check
`positive_data_acceptance` only when every problem it names is one of RULES: any other refusal of
a schema-valid request is a bound the OpenAPI document leaves out, and fails the run. Every other
bound (each parameter's sign, a length, an item count, a whole number, a known name, a pattern)
is in the document itself, and tests/openapi.rs compares it with the core's limits.
docs/RELIABILITY.md lists these rules in words.
"""

import json
import re

import schemathesis

# A field name as the server writes it, under any prefix (a lesson's `steps[0].view.`, a view's
# `view.`): the last part is matched.
ANY = r"(?:^|.*[.\]])"

# (what the rule is, the field's pattern, the reason's pattern), each a rule across fields.
RULES = [
    ("the rod inside the displacer: a_r < a", ANY + r"a_r$", r"rod area must be smaller"),
    ("the hot side above the cold: t_h > t_k", ANY + r"t_[hk]$",
     r"hot side must be hotter|cold side must be colder"),
    ("the engine's numbers within a range it can be computed in", r".*",
     r"numerically ill-conditioned"),
    ("the stops inside the gas spaces: x_stop < V_h0/A, x_stop + y_stop < V_k0/(A - A_r)",
     ANY + r"sim\.[xy]_stop_m$", r"where the (hot|cold) space closes"),
    ("the run's outcome: no gas space closes through the stops (found by running it)",
     ANY + r"sim\.stop_stiffness_n_per_m$", r"a gas space closed"),
    ("the stops' default stiffness, 100 × the larger of k_d and k_p, a double (springs near the "
     "largest double overflow it)", ANY + r"sim\.stop_stiffness_n_per_m$", r"by default .* overflows"),
    ("the displacer's start within its stop", ANY + r"sim\.x0_m$", r"within the displacer's stop"),
    ("T_h's steps in time order, inside the run", ANY + r"t_h_steps\[\d+\]\.at_s$",
     r"after the step before it"),
    ("the old sim.b_load / sim.alternator not beside a load", ANY + r"sim\.(b_load|alternator)$",
     r"requests before the shared load"),
    ("a stroke controller on a load, below the piston's stop, on a field that can hold the "
     "stroke (the linear model runs and stalls within its range)", ANY + r"sim\.controller\.\w+$",
     r"needs a load|below the piston's stop|not a field of the|cannot hold the stroke"),
    ("a load field named is one of the request's load",
     r".*", r"is not a field of the|has no field|the view's \w+ load"),
    ("an alternator's circuit with a resistance or an inductance: R_c + R_l > 0 or L > 0",
     ANY + r"(load\.\w+|sim\.alternator)$", r"no resistance and no inductance"),
    ("a load given in a query: the fields of its kind, each required one", r"^load(_\w+)?$",
     r"unknown field|is required|missing field"),
    ("a design map's axes sweep two different parameters", ANY + r"y[._]param$",
     r"must differ from x\.param"),
    ("a sweep's ends differ, each a value the swept parameter or field takes",
     ANY + r"(?:\w+_)?(from|to)$", r".*"),
    ("a design's variables: from below to, each end a value the variable takes",
     ANY + r"variables\.[\w.]+$", r".*"),
    ("a design's requirements: a min, a max or both, min not above max, power only with a load",
     ANY + r"requirements(\.\w+)?$", r".*"),
    ("a design's goal: an objective or a Pareto front, not both, two different figures",
     ANY + r"(objective|pareto(\.\w+)?)$", r".*"),
    ("a fit: at least one target, the onset and the frequency above 0, a standard deviation "
     "above 0 for each target and none other, unknowns starting above 0 (a saved view's fit "
     "form takes any number: it is checked when the fit runs)",
     ANY + r"(fit\.)?(targets|uncertainties)(\.\w+)?$|^params\.\w+$",
     r"give at least one|must be positive|standard deviation|no target|fitted in log scale"),
    ("a Monte Carlo run: at least one tolerance above 0", ANY + r"tolerances$",
     r"at least one .* tolerance above 0"),
    ("a question: choices for a choice question and none for a number, one answer of its kind",
     ANY + r"(choices|answer(\.\w+)?|unit)$", r".*"),
    ("a zoom's box: each min below its max", ANY + r"zoom\.[a-z_.]+$", r"each min below its max"),
    ("a lesson step a lesson has (state: the lesson must exist)", ANY + r"lesson\.(id|step)$",
     r".*"),
]


# Not a rule but the JSON reader: serde_json's fast float parsing may take a number of 16 or 17
# significant digits as its neighbour (1 ULP), so the largest double below 1, 0.9999999999999999,
# arrives as 1 and a tolerance's `exclusiveMaximum: 1` refuses it. Exact parsing (its
# `float_roundtrip`) would add some 17 kB to each WebAssembly module as sent, the nonlinear one
# past issue 20's 300 kB, and both hosts must read alike; the page's own numbers never come so
# near a bound.
NEIGHBOUR = (ANY + r"tolerances\.[\w.]+$", r"below 1", 1.0)


def listed(problem):
    field = problem.get("field") or ""
    reason = problem.get("reason") or ""
    if re.match(NEIGHBOUR[0], field) and re.search(NEIGHBOUR[1], reason):
        return problem.get("value") == NEIGHBOUR[2]
    return any(re.match(f, field) and re.search(r, reason) for _, f, r in RULES)


# The server's own limits, which every operation documents beside its answers: a request over
# its time (408) or more work than it takes on now (503). A valid request may meet them (a load
# sweep of 100 points, each a 60 s run); they say nothing of the schema.
LIMITS = (408, 503)


@schemathesis.hook
def filter_failure(context, failure, case, response):
    """Keep a failure unless it is one of the server's limits, or a 422 whose every problem is a
    listed rule."""
    if response is not None and response.status_code in LIMITS:
        return False
    if response is None or response.status_code != 422:
        return True
    try:
        body = json.loads(response.content)
    except ValueError:
        return True
    problems = body.get("fields") or [{"field": "", "reason": body.get("error", "")}]
    return not all(listed(p) for p in problems)
