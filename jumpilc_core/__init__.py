"""jumpilc: iterative learning control for precise quadruped target jumping (the reference implementation).

Layers, each a folder, data flowing down the list (a layer imports only the ones above it; ``tests/test_layers.py``):
model, control, io, to, ilc, sim, baselines, hardware, experiments, analysis, viz, report, cli.
"""
