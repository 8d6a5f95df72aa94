"""The driver of the service fuzz tests: hypothesis draws an input class and its values, the
request goes to the real node process, and the answer is judged.

A case says which codes may come back and, for a refusal, which field the message must name;
for an accepted request, `check(response)` compares the answer with the pure function. Every
call must be answered within `bound` s. Hypothesis runs derandomized (the same inputs on every
run, no example database), so a failure reproduces.
"""
import math
import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
from arm_interfaces.msg import ErrorCode
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

CODE_NAMES = {v: k for k, v in vars(ErrorCode).items() if k.isupper() and isinstance(v, int)}
# numbers a hostile or broken client sends: IEEE specials, overflow bait, signed zero, subnormals
HOSTILE = (math.nan, math.inf, -math.inf, 1e300, -1e300, 1.7976931348623157e308, -0.0, 5e-324, 1e-300)
BOUND = 10.0      # s: every answer, at load 4 on 2 cores; the services answer bad input in ~1 ms


@dataclass
class Case:
    input_class: str
    request: object
    codes: tuple                       # accepted ErrorCode values
    expected: str                      # what the page says is expected
    field: Optional[str] = None        # the message of a refusal must contain this
    check: Optional[Callable] = None   # check(response) of an accepted answer


def rng_from(data):
    """A numpy Generator whose seed hypothesis draws: valid configurations come from it."""
    return np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="rng seed"))


def hostile_number():
    return st.sampled_from(HOSTILE)


def within(model, rng, margin=0.05):
    """A configuration inside the joint limits, `margin` rad | m from them."""
    return rng.uniform(model.lower + margin, model.upper - margin)


def fuzz_node(ros, executable, robot, service_type, service, makers, examples, probe, section, title):
    """One node's fuzz test: start `executable` on `robot`, fuzz `service` with `makers`, then
    probe(client) (a valid request, checked against the pure function); the node must still run
    and the tally of inputs is written into its section of docs/robustness.md."""
    from service_probes import Tally
    proc = ros.start(executable, {"robot": robot})
    client = ros.node.create_client(service_type, service)
    tally = Tally(section, f"{service} ({executable}), {title}")
    fuzz(ros, client, tally, service, makers, examples)
    probe(client)
    assert proc.alive(), f"{executable} died"
    tally.write()
    assert tally.total >= 0.95 * examples, f"only {tally.total} inputs of {examples}"


def fuzz(ros, client, tally, interface, makers, examples, bound=BOUND):
    """Send about `examples` cases, an equal share drawn by each of `makers` (data -> Case), and
    judge them. The service is waited for first, so the timed calls are the node's answers."""
    ros.wait_for_service(client)
    for maker in makers:
        _fuzz_one_class(ros, client, tally, interface, maker, max(1, examples // len(makers)), bound)


def _fuzz_one_class(ros, client, tally, interface, maker, examples, bound):
    @settings(derandomize=True, database=None, max_examples=examples, deadline=None,
              phases=(Phase.explicit, Phase.generate, Phase.shrink),
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one(data):
        case = maker(data)
        start = time.monotonic()
        response = ros.call(client, case.request, timeout=bound)
        judge(tally, interface, case, response, time.monotonic() - start, bound)

    one()


def judge(tally, interface, case, response, elapsed, bound=BOUND):
    """Record the answer to `case` and assert it is what the case expects, within `bound` s."""
    code = response.error_code.val
    observed = CODE_NAMES.get(code, str(code))
    if code != ErrorCode.SUCCESS:
        observed += ", field named" if case.field and case.field in response.message else ""
    tally.record(interface, case.input_class, case.expected, observed, elapsed)
    assert code in case.codes, (f"{case.input_class}: got {observed} {response.message!r}, expected "
                                f"{case.expected}")
    if code != ErrorCode.SUCCESS:
        assert response.message, f"{case.input_class}: a refusal without a message"
        assert case.field is None or case.field in response.message, \
            f"{case.input_class}: the message {response.message!r} does not name {case.field!r}"
    elif case.check is not None:
        case.check(response)
    assert elapsed < bound, f"{case.input_class}: answered after {elapsed:.2f} s"


def hammer(ros, tally, services, rounds, bound=BOUND):
    """`rounds` rounds in which every client of every service sends a case at once; the answers
    are judged as fuzz() judges them. services: [(interface, [clients], makers)]."""
    for _, clients, _ in services:
        for client in clients:
            ros.wait_for_service(client)

    @settings(derandomize=True, database=None, max_examples=rounds, deadline=None,
              phases=(Phase.explicit, Phase.generate), suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one_round(data):
        pending = []
        start = time.monotonic()
        for interface, clients, makers in services:
            for client in clients:
                case = data.draw(st.sampled_from(makers))(data)
                pending.append((interface, case, client.call_async(case.request)))
        ros.spin_until(lambda: all(f.done() for _, _, f in pending), bound, "every answer of the round")
        elapsed = time.monotonic() - start
        for interface, case, future in pending:
            judge(tally, f"{interface} x{len(pending)} at once", case, future.result(), elapsed, bound)

    one_round()


def refusal(input_class, request, code, field, expected=None):
    return Case(input_class, request, (code,), expected or f"{CODE_NAMES[code]} naming {field}", field)
