"""tribo_tools.lammps: our core beside its peer, LAMMPS (Debian 12's lmp, 29 Sep 2021).

The shared pieces: peer (the reference input scripts/lammps/vibrated_bed.in: where it is, the world it
sets up, its edits, the contact lines matched to docs/model.md), runner (finding and running lmp, reading
its log), files (LAMMPS data files written and read, dumps read) and ours (the runs of our tribo_bench and
tribo_collide they share). The developer tools on them, behind scripts/collisions, scripts/crosscheck
and scripts/bench: collisions, crosscheck, bench.
"""
