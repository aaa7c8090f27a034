# Scripted visitors for every turn of Tank's desk conversation (mrtm.desk), against two
# CoBots, the directory and Tank:
#   .venv/bin/mrtm-receptionist config/tank.yaml --script config/desk_visitors.yaml
# A list gives the answers to a question Tank asks again; once they are used up the visitor
# says nothing more, which gives the question up.
visitors:
  # a first name in lower case; a misspelt surname; candidates offered and one chosen
  - {name: Bob, wants: visit, person: reid, escort: no}
  - {name: Cleo, wants: visit, person: Simons, escort: no}
  - {name: Dana, wants: visit, person: [Manu, Manuel Ruiz], escort: no}
  # a miss asked again; a miss and giving up; three misses: the front office
  - {name: Ed, wants: visit, person: [Nemo, veloso], escort: no}
  - {name: Finn, wants: visit, person: [Nemo, never mind]}
  - {name: Gus, wants: visit, person: [Nemo, Zed, Noone Else]}
  # the whole name, escorted
  - {name: Alice, wants: visit, person: Manuela Veloso, escort: yes}
  # a topic no guide knows, asked again keeping the known one
  - {name: Hana, wants: tour, interests: [[football, histroy], [architecture]]}
  # joining the tour Hana's guide holds, with their details for it
  - {name: Jo, wants: tour, join: yes, interests: [history], consent: yes, age: 30,
     origin: Peru}
  # an errand not understood, asked again; then no guide is free (both are booked)
  - {name: Ivo, wants: [dunno, tour]}
