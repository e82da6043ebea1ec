# The console's question library: natural-language questions with the Prolog that answers them.
# Each entry: id, question, query, and optionally `needs` (what the data must contain) and `note`
# (shown under the question). Questions that ask for a surface ask for furniture
# (type(Surface, 'FurniturePiece')): objects also touch the hands that carry them.
questions:
  - id: episodes
    question: Which episodes exist?
    query: episode(Episode), episode_tag(Episode, Tag)
  - id: episode-durations
    question: How long did each episode last, and how many events does it have?
    query: >-
      episode(Episode), findall(E, occurs(Episode, E, _, _), Es), length(Es, Events),
      aggregate_all(max(End), (occurs(Episode, _, _, End), End =\= inf), Duration)
  - id: events-when
    question: Which events occurred when in episode u_0?
    query: occurs(u_0, Event, Start, End), type(Event, Type), subclass_of(Type, 'SimulationEvent'), Type \== 'http://knowrob.org/kb/knowrob.owl#SimulationEvent'
  - id: grasps
    question: What was grasped, when?
    query: occurs(Episode, Event, Start, End), type(Event, 'GraspingSomething'), property(Event, objectActedOn, Object)
  - id: grasp-hand
    question: What was grasped with which hand?
    query: occurs(Episode, Event, Start, End), type(Event, 'GraspingSomething'), property(Event, objectActedOn, Object), property(Event, performedBy, Hand)
    needs: grasps with performedBy (2020 logs and later)
  - id: grasp-durations
    question: How long did each grasp take?
    query: occurs(Episode, Event, Start, End), type(Event, 'GraspingSomething'), property(Event, objectActedOn, Object), Duration is End - Start
  - id: object-likely-location
    question: On which furniture did each bowl stand before it was grasped?
    query: >-
      subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime),
      type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object),
      occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'),
      property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface),
      not(Object==Surface), type(Surface, 'FurniturePiece'), time_between(GraspStart, TouchStart, TouchEnd)
  - id: object-likely-location-verbatim
    question: The object-likely-location query of the literature, verbatim
    note: "as published: its Surface is whatever touched the bowl, the grasping hand too"
    query: >-
      subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime),
      type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object),
      occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'),
      property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface),
      not(Object==Surface), time_between(GraspStart, TouchStart, TouchEnd)
  - id: object-likely-location-poses
    question: Where exactly were each bowl and its furniture when the grasp started (with poses)?
    query: >-
      subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime),
      type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object),
      occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'),
      property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface),
      not(Object==Surface), type(Surface, 'FurniturePiece'), time_between(GraspStart, TouchStart, TouchEnd),
      actor_pose(Episode, Object, GraspStart, ObjectPose), actor_pose(Episode, Surface, GraspStart, SurfPose)
    needs: pose logs
  - id: put-on-surface
    question: Which furniture was each grasped object put on?
    query: >-
      occurs(Episode, Event, _, GraspEnd), type(Event, 'GraspingSomething'), property(Event, objectActedOn, Object),
      occurs(Episode, Touch, TouchStart, TouchEnd), type(Touch, 'TouchingSituation'),
      property(Touch, inContact, Object), property(Touch, inContact, Surface), Object \== Surface,
      type(Surface, 'FurniturePiece'), T is GraspEnd + 1.0, time_between(T, TouchStart, TouchEnd)
  - id: contacts-of
    question: What did the bowls touch, and when?
    query: type(Bowl, 'Bowl'), property(Touch, inContact, Bowl), property(Touch, inContact, Other), Other \== Bowl, occurs(_, Touch, Start, End)
  - id: containers
    question: Which objects are containers?
    query: type(Object, 'Container')
  - id: cutlery
    question: Which pieces of cutlery are in the memory?
    query: type(Object, 'Cutlery')
  - id: object-classes
    question: Which classes are bowls?
    query: subclass_of(Class, 'Bowl'), kb:kb_resolve(Class, Class)
  - id: hand-pose
    question: Where was the right hand at the start of RvYS?
    query: actor_pose('RvYS', 'RightHand_uNGy', 0.0, Pose)
    needs: the RvYS episode
  - id: hand-trajectory
    question: How did the right hand move in the first 0.1 s of RvYS?
    query: actor_trajectory('RvYS', 'RightHand_uNGy', 0.0, 0.1, Trajectory)
    needs: the RvYS episode
  - id: object-size
    question: How big is each tray, bowl and cup?
    query: member(C, ['Tray', 'Bowl', 'Cup']), type(Object, C), object_dimensions(Object, [Depth, Width, Height])
    needs: a semantic map
  - id: furniture-states
    question: Which furniture stayed closed, and for how long?
    query: occurs(Episode, Event, Start, End), type(Event, 'FurnitureStateClosed'), property(Event, objectActedOn, Furniture)
  - id: during-event
    question: Which events were going on at t = 20 s in u_0?
    query: occurs(u_0, Event, Start, End), time_between(20.0, Start, End)
  - id: predicates
    question: Which predicates can I use?
    query: kb_predicate(PI, Modes, Summary)
