"""What a run gives its user: the typed result and summary.json (`result`), the console lines
(`console`, `progress`), the frames and the animation (`render`, `drawing`, `video`), the plots
(`plots`) and ParaView files (`paraview`)."""
