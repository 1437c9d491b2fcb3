"""hitab.teams."""
