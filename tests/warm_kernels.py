"""Compile (or load from numba's cache) the kernels of reduced2d that most tests run: two small
driven runs with contacts and the wall, from a sparse and a dense random placement, and free
rods.  Started in the background by the controller of ``pytest -n`` (tests/conftest.py), so
that a fresh clone compiles them once while the workers begin with the 3D tests, not once in
each worker."""
import os
import tempfile


def main():
    import reduced2d
    from reduced2d.experiments.single import free_rod_tracks
    from reduced2d.params import ModelParams, RunParams
    with tempfile.TemporaryDirectory() as tmp:
        for k, rods in enumerate(({"n_rods": 20}, {"area_fraction": 0.6})):   # sparse, dense start
            model, run, config = reduced2d.build({"model": {**rods, "radius": 6.0},
                                                  "run": {"t_end": 0.2, "output_interval": 0.1, "seed": 1}})
            reduced2d.start(model, run, config, os.path.join(tmp, f"warm{k}.h5"), progress=False)
    free_rod_tracks(ModelParams(n_rods=4), RunParams(), 4, 0.1, 2)


if __name__ == "__main__":
    main()
