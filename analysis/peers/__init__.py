"""Side by side with other codes of the same model: Waldrop & Miller's C program (Ciona), its readers and
heartpump's mirror of it."""
