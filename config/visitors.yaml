# A day at the reception desk, played by `make demo`. Times are simulated minutes after
# opening; the demo runs simulated time `time_scale` times faster than real time. Each
# visitor comes to Tank's desk (mrtm-receptionist) with these answers: a tour group's
# first visitor books a guide, the others join that tour (`join`: yes unless said);
# `consent: no` keeps all but the interests from the guides; `picture: FILE` is a photo
# (else Tank draws an avatar); `language: es` (or fr) is the answer to Tank's first
# question, and Tank speaks it from then on (English when not given); `remember: yes`
# asks for a return code, which a later visitor who `returns:` that one gives at the desk;
# `leaves: ID` is a visitor leaving their tour (an operator removes them).
time_scale: 120
content_seed: 3               # the building's content (mrtm.evaluation.generator)
guides:                       # the CoBot tour guides and the topics each knows
  cobot1: {topics: [research, people, history], start: Elevator-1}
  cobot2: {topics: [architecture, history, people], start: Elevator-1}
strategy: own_knowledge       # interests | own_knowledge | others_knowledge
exchange_on: both             # proximity | start | both
day:
  - at: 0
    visitor: {id: alice, name: Alice, wants: visit, person: Manuela Veloso, escort: yes}
  - at: 1
    visitor: {id: bob, name: Bob, wants: visit, person: Reid Simmons, escort: no,
              language: es}
  - at: 2
    tour:
      - {id: anna, name: Anna, age: 34, origin: Spain, interests: [research, people],
         remember: yes}
      - {id: carlos, name: Carlos, age: 27, origin: Portugal, interests: [architecture, history]}
      - {id: dmitri, name: Dmitri, age: 45, interests: [architecture], consent: no}
      - {id: emma, name: Emma, age: 19, origin: Belgium, interests: [research, history]}
  - at: 4                     # late for the group of 2 minutes: joins its running tour
    tour:
      - {id: ivan, name: Ivan, age: 38, origin: Italy, interests: [history, people], join: yes}
  - at: 6
    tour:
      - {id: farah, name: Farah, age: 52, interests: [people, research]}
      - {id: george, name: George, age: 61, origin: USA, interests: [architecture, people]}
      - {id: hana, name: Hana, age: 23, origin: Japan, interests: [history, research]}
  - at: 20                    # Anna leaves her tour (an operator removes her)
    leaves: anna
  - at: 30                    # Anna comes back with her return code and joins a running
    tour:                     # tour: nothing she heard is told to her again
      - {id: anna_again, name: Anna, returns: anna, interests: [research, people, history],
         join: yes}
content:                      # an operator's changes, from the Robot Guide Interface's form
  - at: 3
    item: {id: robot_arm_lab, place: Office-2004, topic: research, level: introduction,
           texts: {en: "The new robot arm lab opened this week.",
                   es: "El nuevo laboratorio de brazos robóticos abrió esta semana.",
                   fr: "Le nouveau laboratoire de bras robotiques a ouvert cette semaine."}}
    retire: [C00017]
answers:                      # what visitors answer when a guide asks (origin, city)
  anna: {origin: Spain, city: Madrid}
  carlos: {origin: Portugal, city: Porto}
  dmitri: {origin: Ukraine, city: Kyiv}
  emma: {origin: Belgium, city: Ghent}
  farah: {origin: Morocco, city: Rabat}
  george: {origin: USA, city: Pittsburgh}
  hana: {origin: Japan, city: Kyoto}
  ivan: {origin: Italy, city: Turin}
