"""Start-up barrier of a writer that joins a running graph: wait until the readers already there
have matched its publishers.

Every topic of the suite is volatile: what a writer publishes before a reader has matched it is
lost to that reader, reliable or not. A controller restarted into a running suite showed both
sides of it under load: its first command never reached a lockstep driver (which then waited for
it for ever), and a recorder matched its ~/controller_state 0.8 s after the first one was sent.
"""
import time


class ReadersMatched:
    """ready() turns True, and stays so, once every publisher of `publishers` has matched as many
    readers as the node's graph shows for its topic and those of `required` at least one (the
    driver a controller commands: without it nothing it sends is of use), or after `timeout` s of
    wall clock (then one warning names what was still unmatched). timeout 0: ready at once."""

    def __init__(self, node, publishers, required=(), timeout=2.0):
        self.node, self.publishers, self.required = node, tuple(publishers), set(required)
        self.deadline = time.monotonic() + timeout
        self.done = timeout <= 0.0
        self.waiting = []          # unmatched() as the last ready() found it

    def unmatched(self):
        """'topic: matched m of n readers' for each publisher still waiting."""
        waiting = []
        for pub in self.publishers:
            matched, on_graph = pub.get_subscription_count(), self.node.count_subscribers(pub.topic_name)
            needed = max(on_graph, 1 if pub in self.required else 0)
            if matched < needed:
                waiting.append(f"{pub.topic_name}: matched {matched} of {needed} reader(s)")
        return waiting

    def ready(self):
        if self.done:
            return True
        self.waiting = self.unmatched()
        if not self.waiting:
            self.done = True
        elif time.monotonic() > self.deadline:
            self.done = True
            self.node.get_logger().warn("starting with unmatched readers (what they miss is lost to "
                                        "them): " + "; ".join(self.waiting))
        return self.done
