# The kit's partitions, the same in every maze: each maze option lists this file in its
# defaults (a maze option may still set its own). Drawings and the camera's renderer use
# this nominal too (mazebot_lab/geometry.py reads it from here).
# Assumed: the paper gives no thickness, but its partitions slide into a track on each side
# of a 12 mm post (section 2.2), so they are thinner than the post: 6 mm leaves 3 mm of
# aluminium each side of the track, and a 178 mm corridor between partition faces. Its
# range: conf/assumptions/paper.yaml.
partition_thickness_m: 0.006
