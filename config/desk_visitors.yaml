# Scripted visitors for every turn of Tank's desk conversation (mrtm.desk), against two
# CoBots, the directory and Tank:
#   .venv/bin/mrtm-receptionist config/tank.yaml --script config/desk_visitors.yaml
# A list gives the answers to a question Tank asks again; once they are used up the visitor
# says nothing more, which gives the question up.
visitors:
  - {name: Bob, wants: visit, person: reid, escort: no}                  # a first name, lower case
  - {name: Cleo, wants: visit, person: Simons, escort: no}               # a misspelt surname
  - {name: Dana, wants: visit, person: [Manu, Manuel Ruiz], escort: no}  # candidates offered, one chosen
  - {name: Ed, wants: visit, person: [Nemo, veloso], escort: no}         # a miss, asked again
  - {name: Finn, wants: visit, person: [Nemo, never mind]}               # a miss, then giving up
  - {name: Gus, wants: visit, person: [Nemo, Zed, Noone Else]}           # three misses: the front office
  - {name: Alice, wants: visit, person: Manuela Veloso, escort: yes}     # the whole name, escorted
  - {name: Hana, wants: tour, interests: [[robots, histroy], [architecture]]}  # an unknown topic, asked again
  - {name: Ivo, wants: [dunno, tour]}                                    # an errand not understood; no guide free
