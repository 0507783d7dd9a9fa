"""A taught task as a URScript program for a real UR-10, and a dry run of it in the cell.

- :mod:`studio.urscript.segments`: the motion segments of a task, computed once from the
  studio's own planning and IK (pure: no file format, no robot);
- :mod:`studio.urscript.emit`: those segments written as a standalone URScript program;
- :mod:`studio.urscript.parse`: the subset of URScript the exporter writes, read back with
  a real grammar (``grammar.lark``), errors naming line and column;
- :mod:`studio.urscript.dry_run`: a parsed program executed on a robot cell through the
  seam's commands, judged like any execution.
"""
