#!/usr/bin/env python3
"""Graph exports read back with NetworkX: check_graph.py MAP.h5 MAP.graphml MAP.edges [FG.h5 FG.graphml FG.edges].

The map's GraphML has one node per state (K) with its φ_J (exactly) and catalog flag, and
one edge per /map/transitions row with its count; the edge list has the same edges; the
deterministic edges are dest. The same for a family-graph file (families, /edges).
"""
import sys

import h5py
import networkx as nx
import numpy as np

import msfam

fails = []


def check(ok, what):
    if not ok:
        fails.append(what)
        print("FAIL", what)


def node_index(g):
    return {n: int(str(n).lstrip("n")) for n in g.nodes}


def main():
    m = msfam.load(sys.argv[1])
    g = nx.read_graphml(sys.argv[2])
    idx = node_index(g)
    check(g.is_directed(), "map GraphML is not directed")
    check(g.number_of_nodes() == m.states, f"map nodes {g.number_of_nodes()} != K = {m.states}")
    check(g.number_of_edges() == len(m.transitions_from),
          f"map edges {g.number_of_edges()} != transitions {len(m.transitions_from)}")
    phi = np.zeros(m.states)
    for n, d in g.nodes(data=True):
        phi[idx[n]] = d["phi_j"]
        check(d["catalog"] == int(idx[n] < m.catalog_states), f"node {n}: catalog flag")
    check(np.array_equal(phi, m.phi_j), "map node phi_j differ from /map/phi_j")
    got = sorted((idx[a], idx[b], d["count"]) for a, b, d in g.edges(data=True))
    want = sorted(zip(m.transitions_from.tolist(), m.transitions_to.tolist(), m.transitions_count.tolist()))
    check(got == want, "map GraphML edges differ from /map/transitions")
    det = sorted((idx[a], idx[b]) for a, b, d in g.edges(data=True) if d["deterministic"])
    check(det == sorted((i, int(t)) for i, t in enumerate(m.dest) if t >= 0), "deterministic edges are not dest")
    e = nx.read_edgelist(sys.argv[3], nodetype=int, create_using=nx.MultiDiGraph,
                         data=[("count", int), ("deterministic", int)])
    check(sorted((a, b, d["count"]) for a, b, d in e.edges(data=True)) == want, "map edge list differs")
    print(f"     map: {g.number_of_nodes()} nodes, {g.number_of_edges()} edges, "
          f"{len(det)} deterministic; edge list {e.number_of_edges()} edges")
    if len(sys.argv) > 4:
        with h5py.File(sys.argv[4], "r") as f:
            F = len(f["families/length"])
            edges = sorted(zip(f["edges/from"][()].tolist(), f["edges/to"][()].tolist(),
                               f["edges/jumps"][()].tolist(), f["edges/kinks"][()].tolist()))
            length = f["families/length"][()]
        g = nx.read_graphml(sys.argv[5])
        idx = node_index(g)
        check(g.number_of_nodes() == F, f"family graph nodes {g.number_of_nodes()} != {F}")
        check(g.number_of_edges() == len(edges), f"family graph edges {g.number_of_edges()} != {len(edges)}")
        got = sorted((idx[a], idx[b], d["jumps"], d["kinks"]) for a, b, d in g.edges(data=True))
        check(got == edges, "family graph edges differ from /edges")
        lg = np.zeros(F)
        for n, d in g.nodes(data=True):
            lg[idx[n]] = d["length"]
        check(np.array_equal(lg, length), "family lengths differ")
        e = nx.read_edgelist(sys.argv[6], nodetype=int, create_using=nx.MultiDiGraph,
                             data=[("jumps", int), ("kinks", int)])
        check(sorted((a, b, d["jumps"], d["kinks"]) for a, b, d in e.edges(data=True)) == edges,
              "family edge list differs")
        print(f"     family graph: {F} nodes, {len(edges)} edges")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
