# The oneTBB flow graph that wires the stages (database job): added with the archive.
