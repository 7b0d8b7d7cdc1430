"""The racetrack's FHN cable alone (no fluid): the electrophysiology map over D and the pacemaker stimulus."""
