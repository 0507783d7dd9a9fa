"""The engine every front end drives: the session (routes events) and the documents it shows."""
