"""One run's file -> its numbers: beat windows, periodicity, batch means, waveform and phase measures."""
