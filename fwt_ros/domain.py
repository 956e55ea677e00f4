"""Who is on a ROS domain: the check behind `fwt run`'s choice of a free domain and its refusal of a
domain another fwt graph uses."""
from __future__ import annotations

import os
import time

#: nodes whose presence on a domain means another fwt graph uses it
GRAPH_NODES = ('plant', 'environment', 'recorder', 'player')


def probe_domain(domain_id: int, wait: float = 0.6, namespace: str = 'fwt') -> dict:
    """What runs on a ROS domain (loopback discovery): {'nodes': [...], 'graph': bool}.

    ``graph`` is true when an fwt graph uses the domain in ``namespace`` (a plant, environment, recorder or
    player node in /NAMESPACE, or a publisher of /NAMESPACE/measurement); graphs of other namespaces may
    share the domain. ``nodes``: every node's fully qualified name. Waits up to ``wait`` s for discovery
    (the fast discovery profile answers within about 0.1 s) and returns as soon as an fwt graph is seen.
    """
    import rclpy
    from rclpy.node import Node
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(domain_id))
    try:
        node = Node('_fwt_domain_probe', context=ctx, enable_rosout=False, start_parameter_services=False)
        end = time.monotonic() + wait
        names: list = []
        graph = False
        while True:
            found = [(n, ns) for n, ns in node.get_node_names_and_namespaces() if n != '_fwt_domain_probe']
            names = sorted({(ns.rstrip('/') + '/' + n) for n, ns in found})
            graph = (any(n in GRAPH_NODES and ns.strip('/') == namespace for n, ns in found)
                     or node.count_publishers(f'/{namespace}/measurement') > 0)
            if graph or time.monotonic() >= end:
                break
            time.sleep(0.05)
        node.destroy_node()
        return {'nodes': names, 'graph': graph}
    finally:
        rclpy.try_shutdown(context=ctx)
