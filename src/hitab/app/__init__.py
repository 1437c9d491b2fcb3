"""The web trainer: a FastAPI server and a static page (nothing else in hitab imports it)."""
