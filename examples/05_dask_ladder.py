"""An ensemble on Dask: the comparison's ladder of packings (two packings of the small cliff,
first failure only) run on a distributed.LocalCluster, one demla.cliff per worker process,
then gathered into the ladder as `demla compare --ladder` gathers it (the same jobs give the
same numbers). With a real cluster, give distributed.Client its scheduler's address instead.
Run: python3 examples/05_dask_ladder.py  (writes out/py-ladder/)"""
import distributed

import demla
from demla import ensemble

options = dict(ladder_lambdas=[400], ladder_seeds=2, ladder_settings=False, failures=1, figures=False)

if __name__ == "__main__":
    jobs = ensemble.ladder_jobs("cliff-uniform-small", "out/py-ladder", **options)
    print(f"{len(jobs)} DEM runs (job list also in out/py-ladder/jobs: jobs.txt, slurm_array.sh)")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        for done in client.gather(client.map(ensemble.run_job, jobs)):
            print(f"  {'ran' if done['ran'] else 'cached'}: {done['result_file']}")
    report = ensemble.ladder_report("cliff-uniform-small", "out/py-ladder", **options)
    for rung in report.ladder.rungs:
        print(f"  {rung.name}: {rung.particles} discs, first-failure c error {100 * rung.error_c_first:+.1f} %")
    for b in report.ladder.by_lambda:
        print(f"  lambda {b['lambda']:g}: mean {100 * b.mean_error_c_first:+.1f} % over {b.runs} packings")
