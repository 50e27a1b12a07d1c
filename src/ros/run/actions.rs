//! The two actions' DDS side: the NavigateToPose client that carries the core's goals to Nav2,
//! and the FindObject server that carries episodes from other nodes. Each waits for DDS in
//! tasks of its own and reports back to the loop through [`Event`]s; what the answers mean is
//! the core's (core/nav2.rs, core/find.rs).

use super::io::Event;
use super::{ACTION_STATUS_QOS, SERVICE_QOS, dds};
use crate::ros::core::{FindEnd, FindStatus, NavOutcome};
use crate::ros::msgs::{
    FindObjectFeedback, FindObjectGoal, FindObjectResult, NavigateToPoseFeedback, NavigateToPoseGoal, NavigateToPoseResult, PoseStamped,
};
use futures::{FutureExt, StreamExt};
use ros2_client::action::{
    ActionClientQosPolicies, ActionServerQosPolicies, CancelHandle, ExecutingGoalHandle, GoalEndStatus, GoalId, GoalStatusEnum,
    NewGoalHandle,
};
use ros2_client::{ActionClient, ActionTypeName, AsyncActionServer, Name, Node, RmwRequestId, ServiceMapping};
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::Duration;
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender};

/// How long a NavigateToPose server may take to answer a goal before it counts as absent.
const NAV2_ANSWER: Duration = Duration::from_secs(5);
/// How often results and cancel answers are collected.
const NAV2_POLL: Duration = Duration::from_millis(50);

type NavigateToPose = ActionClient<NavigateToPoseGoal, NavigateToPoseResult, NavigateToPoseFeedback>;

/// What the loop asks of the NavigateToPose driver.
enum Nav2Command {
    Send { number: u64, goal: NavigateToPoseGoal },
    Cancel(GoalId),
}

/// The NavigateToPose client. One task drives it: ros2-client's service clients hand each
/// response to whichever waiter reads it first, so two goals awaited at once could lose each
/// other's answers. It sends goals one at a time and collects every result itself.
pub(super) struct Nav2Client {
    client: Rc<NavigateToPose>,
    commands: UnboundedSender<Nav2Command>,
    /// The driver's end of `commands`, until it starts.
    queue: Option<UnboundedReceiver<Nav2Command>>,
    events: UnboundedSender<Event>,
    /// The core's goal numbers and Nav2's ids, oldest first.
    goal_ids: VecDeque<(u64, GoalId)>,
    /// Goals cancelled before Nav2 had accepted them: cancelled once it does.
    cancel_when_accepted: Vec<u64>,
}

impl Nav2Client {
    pub(super) fn create(node: &mut Node, action: &str, events: UnboundedSender<Event>) -> Result<Self, String> {
        let name = Name::parse(action).map_err(dds(action))?;
        let qos = ActionClientQosPolicies {
            goal_service: SERVICE_QOS,
            result_service: SERVICE_QOS,
            cancel_service: SERVICE_QOS,
            feedback_subscription: SERVICE_QOS,
            status_subscription: ACTION_STATUS_QOS,
        };
        let client = node
            .create_action_client::<NavigateToPoseGoal, NavigateToPoseResult, NavigateToPoseFeedback>(
                ServiceMapping::Enhanced,
                &name,
                &ActionTypeName::new("nav2_msgs", "NavigateToPose"),
                qos,
            )
            .map_err(dds(action))?;
        let client = Rc::new(client);
        // one reader of all feedback, sorted by goal in the loop
        let (reader, tx) = (client.clone(), events.clone());
        tokio::task::spawn_local(async move {
            let mut feedback = std::pin::pin!(reader.feedback_subscription().async_stream());
            while let Some(message) = feedback.next().await {
                if let Ok((message, _)) = message {
                    let _ =
                        tx.send(Event::Nav2Feedback { goal_id: message.goal_id, distance_remaining: message.feedback.distance_remaining });
                }
            }
        });
        let (commands, queue) = tokio::sync::mpsc::unbounded_channel();
        Ok(Nav2Client { client, commands, queue: Some(queue), events, goal_ids: VecDeque::new(), cancel_when_accepted: Vec::new() })
    }

    /// Starts the driver, once the node has all its entities (it waits on the node's discovery).
    pub(super) fn start(&mut self, node: Rc<Node>) {
        if let Some(queue) = self.queue.take() {
            tokio::task::spawn_local(drive(self.client.clone(), node, queue, self.events.clone()));
        }
    }

    /// Sends goal `number`; its acceptance and result come back as events.
    pub(super) fn send(&mut self, number: u64, pose: PoseStamped, behavior_tree: String) {
        let _ = self.commands.send(Nav2Command::Send { number, goal: NavigateToPoseGoal { pose, behavior_tree } });
    }

    /// Nav2 accepted goal `number` as `goal_id`; a goal cancelled meanwhile is cancelled now.
    pub(super) fn accepted(&mut self, number: u64, goal_id: GoalId) {
        self.goal_ids.push_back((number, goal_id));
        // goals of a server that died never end: the oldest are forgotten
        if self.goal_ids.len() > KEPT_GOALS {
            self.goal_ids.pop_front();
        }
        if let Some(i) = self.cancel_when_accepted.iter().position(|n| *n == number) {
            self.cancel_when_accepted.swap_remove(i);
            self.cancel(number);
        }
    }

    /// Cancels goal `number` (once accepted, if it is not yet).
    pub(super) fn cancel(&mut self, number: u64) {
        match self.goal_id(number) {
            Some(goal_id) => {
                let _ = self.commands.send(Nav2Command::Cancel(goal_id));
            }
            None if !self.cancel_when_accepted.contains(&number) => self.cancel_when_accepted.push(number),
            None => {}
        }
    }

    /// Cancels goal `number` at once, without waiting for an answer: the loop is ending.
    pub(super) fn cancel_at_exit(&self, number: u64) {
        if let Some(goal_id) = self.goal_id(number) {
            let _ = self.client.cancel_goal(goal_id);
        }
    }

    /// Goal `number` is over: forgotten.
    pub(super) fn ended(&mut self, number: u64) {
        self.goal_ids.retain(|(n, _)| *n != number);
        self.cancel_when_accepted.retain(|n| *n != number);
    }

    /// A new core numbers its goals from 1 again: the goals of the one before are cancelled and
    /// forgotten.
    pub(super) fn forget_all(&mut self) {
        for (_, goal_id) in self.goal_ids.drain(..) {
            let _ = self.commands.send(Nav2Command::Cancel(goal_id));
        }
        self.cancel_when_accepted.clear();
    }

    fn goal_id(&self, number: u64) -> Option<GoalId> {
        self.goal_ids.iter().find(|(n, _)| *n == number).map(|(_, id)| *id)
    }

    /// The core's number of Nav2's goal `goal_id`.
    pub(super) fn number_of(&self, goal_id: &GoalId) -> Option<u64> {
        self.goal_ids.iter().find(|(_, id)| id == goal_id).map(|(n, _)| *n)
    }
}

type GoalAnswer = Result<Result<(GoalId, ros2_client::action::SendGoalResponse), String>, tokio::time::error::Elapsed>;

/// Sends `goal` once a server is matched, and waits for its answer, all within [`NAV2_ANSWER`].
/// The goal's id is ours, so that a goal answered too late can still be cancelled.
async fn send_goal(client: &NavigateToPose, node: &Node, goal: NavigateToPoseGoal) -> (GoalAnswer, Option<GoalId>) {
    let mut sent = None;
    let answer = tokio::time::timeout(NAV2_ANSWER, async {
        client.goal_client().wait_for_service(node).await;
        let (request, goal_id) = client.send_goal(goal).map_err(|e| format!("{e:?}"))?;
        sent = Some(goal_id);
        loop {
            match client.receive_goal_response(request) {
                Ok(Some(response)) => return Ok((goal_id, response)),
                Ok(None) => tokio::time::sleep(NAV2_POLL / 5).await,
                Err(e) => return Err(format!("{e:?}")),
            }
        }
    })
    .await;
    (answer, sent)
}

/// The graph's next change, or never without a spinner.
async fn next_event(graph: &mut Option<futures::stream::LocalBoxStream<'static, ros2_client::dds::NodeEvent>>) -> Option<()> {
    match graph {
        Some(events) => events.next().await.map(|_| ()),
        None => futures::future::pending().await,
    }
}

/// Goals kept track of at most: a Nav2 that dies while goals run never answers for them.
const KEPT_GOALS: usize = 16;

/// The goal to send now, after the cancels queued with it are sent: of the goals queued (while
/// the driver waited for an answer) only the latest goes, and the others end as cancelled (the
/// core has moved on from them).
fn latest(
    first: Nav2Command,
    queue: &mut UnboundedReceiver<Nav2Command>,
    client: &NavigateToPose,
    events: &UnboundedSender<Event>,
) -> Option<(u64, NavigateToPoseGoal)> {
    let mut chosen = None;
    for command in std::iter::once(first).chain(std::iter::from_fn(|| queue.try_recv().ok())) {
        match command {
            Nav2Command::Cancel(goal_id) => {
                let _ = client.cancel_goal(goal_id);
            }
            Nav2Command::Send { number, goal } => {
                if let Some((older, _)) = chosen.replace((number, goal)) {
                    let _ = events.send(Event::Nav2Ended { number: older, outcome: NavOutcome::Canceled });
                }
            }
        }
    }
    chosen
}

/// The driver: goals sent one at a time, each once a server is matched (a request sent before
/// is lost) and awaited for its acceptance; results (asked for once a goal is accepted) and
/// cancel answers collected every [`NAV2_POLL`].
async fn drive(client: Rc<NavigateToPose>, node: Rc<Node>, mut commands: UnboundedReceiver<Nav2Command>, events: UnboundedSender<Event>) {
    // few at a time (a goal, and the ones it preempted until their results come)
    let mut awaiting_result: Vec<(RmwRequestId, u64)> = Vec::new();
    let mut poll = tokio::time::interval(NAV2_POLL);
    // one subscription to the graph's changes for the driver's life (each check of a server's
    // match makes one more, which the node drops at its next change)
    let mut graph = node.status_receiver().map(|events| events.boxed_local());
    loop {
        tokio::select! {
            command = commands.recv() => {
                let Some(first) = command else { return };
                let Some((number, goal)) = latest(first, &mut commands, &client, &events) else { continue };
                let (answer, sent) = send_goal(&client, &node, goal).await;
                let outcome = match answer {
                    Ok(Ok((goal_id, response))) if response.accepted => {
                        let _ = events.send(Event::Nav2Accepted { number, goal_id });
                        match client.request_result(goal_id) {
                            Ok(request) => {
                                awaiting_result.push((request, number));
                                // a goal whose server died never gets its result: the oldest go
                                if awaiting_result.len() > KEPT_GOALS {
                                    awaiting_result.remove(0);
                                }
                                continue;
                            }
                            Err(e) => NavOutcome::Unavailable(format!("its result could not be asked for: {e:?}")),
                        }
                    }
                    Ok(Ok(_)) => NavOutcome::Rejected("Nav2 refused the goal".into()),
                    Ok(Err(e)) => NavOutcome::Unavailable(format!("the goal could not be sent: {e}")),
                    Err(_) => {
                        // a server that accepts it after all must not be left driving to it
                        if let Some(goal_id) = sent {
                            let _ = client.cancel_goal(goal_id);
                        }
                        NavOutcome::Unavailable(format!("no NavigateToPose server answered within {NAV2_ANSWER:?}"))
                    }
                };
                let _ = events.send(Event::Nav2Ended { number, outcome });
            }
            _ = poll.tick() => {
                while let Ok(Some((request, response))) = client.result_client().receive_response() {
                    let Some(i) = awaiting_result.iter().position(|(r, _)| *r == request) else { continue };
                    let (_, number) = awaiting_result.swap_remove(i);
                    let outcome = match response.status {
                        GoalStatusEnum::Succeeded => NavOutcome::Succeeded,
                        GoalStatusEnum::Canceled => NavOutcome::Canceled,
                        // a server that does not know the goal (started anew) says nothing of it
                        GoalStatusEnum::Unknown => NavOutcome::Unavailable("the server does not know the goal (restarted?)".into()),
                        _ => NavOutcome::Aborted { error_code: response.result.error_code, error_msg: response.result.error_msg },
                    };
                    let _ = events.send(Event::Nav2Ended { number, outcome });
                }
                // cancel answers say nothing the result will not
                while let Ok(Some(_)) = client.cancel_client().receive_response() {}
            }
            // the graph changed: a server gone (DDS saw its participant's lease run out) sends no
            // result, so its goals end here, and the core sends its goal again once one is back
            Some(_) = next_event(&mut graph) => {
                if !awaiting_result.is_empty() && client.goal_client().wait_for_service(&node).now_or_never().is_none() {
                    for (_, number) in awaiting_result.drain(..) {
                        let outcome = NavOutcome::Unavailable("the NavigateToPose server went away while the goal ran".into());
                        let _ = events.send(Event::Nav2Ended { number, outcome });
                    }
                }
            }
        }
    }
}

type FindObject = AsyncActionServer<FindObjectGoal, FindObjectResult, FindObjectFeedback>;

/// The FindObject goal being served: its id, its handle once executing, and its end when that
/// came before the handle.
struct Served {
    goal_id: GoalId,
    executing: Option<ExecutingGoalHandle<FindObjectGoal>>,
    ended: Option<FindEnd>,
}

/// The FindObject server.
pub(super) struct FindServer {
    server: Rc<FindObject>,
    events: UnboundedSender<Event>,
    served: Option<Served>,
    /// Ends of goals replaced before they were executing, kept for when they are.
    ended_early: VecDeque<(GoalId, FindEnd)>,
}

/// How long a FindObject client has to ask for its result before the server gives up on it.
const RESULT_WAIT: Duration = Duration::from_secs(60);

impl FindServer {
    pub(super) fn create(node: &mut Node, action: &str, events: UnboundedSender<Event>) -> Result<Self, String> {
        let name = Name::parse(action).map_err(dds(action))?;
        let qos = ActionServerQosPolicies {
            goal_service: SERVICE_QOS,
            result_service: SERVICE_QOS,
            cancel_service: SERVICE_QOS,
            feedback_publisher: SERVICE_QOS,
            status_publisher: ACTION_STATUS_QOS,
        };
        let server = node
            .create_action_server::<FindObjectGoal, FindObjectResult, FindObjectFeedback>(
                ServiceMapping::Enhanced,
                &name,
                &ActionTypeName::new(crate::ros::msgs::PACKAGE, "FindObject"),
                qos,
            )
            .map_err(dds(action))?;
        let server = Rc::new(AsyncActionServer::new(server));
        let (goals, tx) = (server.clone(), events.clone());
        tokio::task::spawn_local(async move {
            loop {
                match goals.receive_new_goal().await {
                    Ok(handle) => {
                        let goal = goals.get_new_goal(handle.clone());
                        let _ = tx.send(Event::FindGoal { handle, goal });
                    }
                    Err(e) => {
                        let _ = tx.send(Event::Warn(format!("a FindObject goal could not be read: {e:?}")));
                    }
                }
            }
        });
        let (cancels, tx) = (server.clone(), events.clone());
        tokio::task::spawn_local(async move {
            loop {
                match cancels.receive_cancel_request().await {
                    Ok(cancel) => {
                        let _ = tx.send(Event::FindCancel(cancel));
                    }
                    Err(e) => {
                        let _ = tx.send(Event::Warn(format!("a FindObject cancel request could not be read: {e:?}")));
                    }
                }
            }
        });
        Ok(FindServer { server, events, served: None, ended_early: VecDeque::new() })
    }

    /// Takes a goal the core accepted: it executes from now on.
    pub(super) fn accept(&mut self, handle: NewGoalHandle<FindObjectGoal>) {
        let goal_id = handle.goal_id();
        if let Some(Served { goal_id: replaced, ended: Some(end), .. }) = self.served.take() {
            self.ended_early.push_back((replaced, end));
            if self.ended_early.len() > KEPT_GOALS {
                self.ended_early.pop_front();
            }
        }
        self.served = Some(Served { goal_id, executing: None, ended: None });
        let (server, events) = (self.server.clone(), self.events.clone());
        tokio::task::spawn_local(async move {
            let executing = match server.accept_goal(handle).await {
                Ok(accepted) => server.start_executing_goal(accepted).await,
                Err(e) => Err(e),
            };
            let event = match executing {
                Ok(executing) => Event::FindExecuting(executing),
                Err(e) => Event::Warn(format!("the FindObject goal could not be accepted: {e:?}")),
            };
            let _ = events.send(event);
        });
    }

    /// Refuses a goal, saying why in the log (the action's answer carries no reason).
    pub(super) fn reject(&self, handle: NewGoalHandle<FindObjectGoal>) {
        let server = self.server.clone();
        tokio::task::spawn_local(async move {
            let _ = server.reject_goal(handle).await;
        });
    }

    /// The goal is executing: feedback may go out, and an end that came first goes now.
    pub(super) fn executing(&mut self, handle: ExecutingGoalHandle<FindObjectGoal>) {
        let Some(served) = self.served.as_mut().filter(|s| s.goal_id == handle.goal_id()) else {
            // ended and replaced before it started: it ends as it ended
            let early = self.ended_early.iter().position(|(id, _)| *id == handle.goal_id());
            let end = early.and_then(|i| self.ended_early.remove(i)).map(|(_, end)| end);
            let replaced = || FindEnd {
                status: FindStatus::Aborted,
                result: FindObjectResult {
                    error_code: FindObjectResult::PREEMPTED,
                    error_msg: "preempted".into(),
                    explanation: "preempted".into(),
                    ..Default::default()
                },
            };
            return self.respond(handle, end.unwrap_or_else(replaced));
        };
        match served.ended.take() {
            Some(end) => {
                self.served = None;
                self.respond(handle, end);
            }
            None => served.executing = Some(handle),
        }
    }

    pub(super) fn feedback(&self, feedback: FindObjectFeedback) {
        if let Some(handle) = self.served.as_ref().and_then(|s| s.executing.clone()) {
            let server = self.server.clone();
            tokio::task::spawn_local(async move {
                let _ = server.publish_feedback(handle, feedback).await;
            });
        }
    }

    /// The goal being served ended so.
    pub(super) fn finish(&mut self, end: FindEnd) {
        let Some(served) = self.served.as_mut() else { return };
        match served.executing.take() {
            Some(handle) => {
                self.served = None;
                self.respond(handle, end);
            }
            None => served.ended = Some(end),
        }
    }

    /// A cancel request: accepted for the goal being served, if it names it. True when it did.
    pub(super) fn cancel(&self, cancel: CancelHandle) -> bool {
        let served = self.served.as_ref().map(|s| s.goal_id).filter(|id| cancel.contains_goal(id));
        let server = self.server.clone();
        tokio::task::spawn_local(async move {
            let _ = server.respond_to_cancel_requests(&cancel, served.into_iter()).await;
        });
        served.is_some()
    }

    fn respond(&self, handle: ExecutingGoalHandle<FindObjectGoal>, end: FindEnd) {
        let server = self.server.clone();
        let status = match end.status {
            FindStatus::Succeeded => GoalEndStatus::Succeeded,
            FindStatus::Aborted => GoalEndStatus::Aborted,
            FindStatus::Canceled => GoalEndStatus::Canceled,
        };
        tokio::task::spawn_local(async move {
            // waits for the client's result request (rclpy sends it once the goal is accepted),
            // but not for ever
            let _ = tokio::time::timeout(RESULT_WAIT, server.send_result_response(handle, status, end.result)).await;
        });
    }
}
