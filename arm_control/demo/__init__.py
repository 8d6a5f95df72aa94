"""The main job, `./arm demo`: `main` (entry point), `script` (the steps and their thresholds),
`suite` (brings the nodes up), `client` (calls their interfaces), `steps` and `contact_steps`
(each step), `data` and `output` (bag read-back, files), `report` (summary and plots), `progress`
(the console lines) and `view` (the live Foxglove view)."""
